"""Turbine data: the presets and TOML turbine files.

* presets :data:`PRESETS`: ``paper-600kw`` (the paper's turbine) and
  ``nrel-5mw`` (NREL's 5 MW reference turbine with ROSCO's Cp table,
  shipped under ``windctl/model/turbines/data``, Apache-2.0);
* :func:`read_turbine_file` — a ``.toml`` turbine file.

Both give the keyword arguments of :class:`windctl.model.turbine.TurbineParams`;
:func:`windctl.model.turbine.load_turbine` builds the turbine from a name,
a file or an object.
"""

from .presets import PRESETS, preset, data_file
from .files import read_turbine_file, TURBINE_FILE_KEYS, FILE_DEFAULTS

__all__ = ["PRESETS", "preset", "data_file", "read_turbine_file",
           "TURBINE_FILE_KEYS", "FILE_DEFAULTS"]
