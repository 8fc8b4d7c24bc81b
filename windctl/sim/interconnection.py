"""python-control's interconnection, solving each sample's algebraic loop once.

For a sampled (discrete-time) system, :func:`control.input_output_response`
evaluates, at each sample, the system's output and then its update, both at
the same time, state and input.  For an interconnection, each of the two
first solves the blocks' static (feedthrough) loop by fixed-point passes
over every block's output function, so the same solution is computed twice
a sample.  :class:`Interconnection` is python-control's
:class:`control.InterconnectedSystem` that remembers its last solution, so
each sample solves the loop once: the same samples to the bit, in about
two thirds of the time.

The blocks' output functions must be pure (their outputs depend on the
time, the state, the input and the parameters only), as python-control's
own blocks and windctl's are; the remembered solution is dropped whenever
the parameters are set (at the start of every simulation).
"""

import numpy as np
import control as ct

from .._checks import InputTypeError, check_instance

__all__ = ["Interconnection", "interconnect"]


class Interconnection(ct.InterconnectedSystem):
    """A :class:`control.InterconnectedSystem` that remembers the solution
    of its static loop at the last (t, x, u) it was solved at.

    Made by :func:`interconnect`; everything else is python-control's.
    """

    _static_io = None       # (key of (t, x, u), (ulist, ylist)) last solved

    def _update_params(self, params):
        self._static_io = None
        super()._update_params(params)

    def _compute_static_io(self, t, x, u):
        # the key is the bytes of (t, x, u): NaN states (unused buffers)
        # match, and -0.0 and 0.0 do not
        key = (np.float64(t).tobytes(), np.asarray(x, float).tobytes(),
               np.asarray(u, float).tobytes())
        last = self._static_io
        if last is not None and last[0] == key:
            return last[1]
        solved = super()._compute_static_io(t, x, u)
        self._static_io = (key, solved)
        return solved


def interconnect(syslist, **kwargs):
    """:func:`control.interconnect`, as an :class:`Interconnection`.

    Parameters
    ----------
    syslist : list of control.InputOutputSystem
        The blocks.
    **kwargs
        As :func:`control.interconnect` (``connections``, ``inplist``,
        ``outlist``, ``inputs``, ``outputs``, ``name``, ...).

    Raises
    ------
    InputTypeError
        If `syslist` is not a non-empty list or tuple of python-control
        systems.

    Returns
    -------
    sys : Interconnection or control.InputOutputSystem
        The interconnection; a linear one (all blocks state-space) is
        python-control's :class:`control.LinearICSystem`, as
        :func:`control.interconnect` makes it.

    Examples
    --------
    >>> import control as ct
    >>> gain = ct.nlsys(None, lambda t, x, u, params: 2 * u, inputs="u",
    ...                 outputs="y", dt=0.1, name="gain")
    >>> integ = ct.nlsys(lambda t, x, u, params: x + u, None, inputs="y",
    ...                  outputs="z", states=1, dt=0.1, name="sum")
    >>> sys = interconnect([gain, integ], inputs="u", outputs="z")
    >>> type(sys).__name__
    'Interconnection'
    >>> ct.input_output_response(sys, np.arange(3) * 0.1, 1.0).outputs.tolist()
    [0.0, 2.0, 4.0]
    """
    if not isinstance(syslist, (list, tuple)) or not syslist:
        raise InputTypeError(f"syslist must be a non-empty list of "
                             f"python-control systems, got {syslist!r}")
    for k, block in enumerate(syslist):
        check_instance(f"syslist[{k}]", block, ct.InputOutputSystem)
    sys = ct.interconnect(syslist, **kwargs)
    if type(sys) is ct.InterconnectedSystem:
        sys.__class__ = Interconnection
    return sys
