"""Wind speed signals for windctl's loops.

* :mod:`windctl.wind.paper` — the paper's harmonic winds (Table III) and
  simple deterministic winds (constant, step, ramp, a given series);
* :mod:`windctl.wind.files` — series from CSV files and from TurbSim/OpenFAST
  hub-height (``.hh``) files;
* :mod:`windctl.wind.turbulence` — IEC 61400-1 turbulent hub-height wind
  (NTM/ETM, Kaimal spectrum, σ₁-scaled records, optional rotor-effective
  wind from the IEC coherence disc average);
* :mod:`windctl.wind.gusts` — IEC extreme operating gust and the speed part
  of the extreme coherent gust.

Every public name of the sub-modules is available from ``windctl.wind``.
Wind speeds are in m/s, times in s; every wind is checked to be > 0.
"""

from . import paper, files, turbulence, gusts
from .paper import *          # noqa: F401,F403
from .files import *          # noqa: F401,F403
from .turbulence import *     # noqa: F401,F403
from .gusts import *          # noqa: F401,F403

__all__ = [*paper.__all__, *files.__all__, *turbulence.__all__,
           *gusts.__all__]
