"""Rotor-performance surfaces behind one protocol (value and gradients).

* :class:`RotorSurface` — the protocol: ``cp``, ``gradient``,
  ``lambda_range``, ``beta_range`` (optionally ``ct``, ``cq``);
* :class:`AnalyticSurface` — the paper's analytic Cp (Table II);
* :class:`TableSurface` — a tabulated Cp (ROSCO ``Cp_Ct_Cq`` files) with a
  bicubic spline, its reader and writer, and the per-cell bicubic patches
  for a numba engine.
"""

from .protocol import RotorSurface, is_rotor_surface
from .analytic import AnalyticSurface
from .table import (RotorTable, RotorTableError, read_rotor_table,
                    write_rotor_table, TableSurface, hermite_patches,
                    bicubic_eval, bicubic_eval_point,
                    bicubic_kernels)

__all__ = ["RotorSurface", "is_rotor_surface", "AnalyticSurface",
           "RotorTable", "RotorTableError", "read_rotor_table",
           "write_rotor_table", "TableSurface", "hermite_patches",
           "bicubic_eval", "bicubic_eval_point", "bicubic_kernels"]
