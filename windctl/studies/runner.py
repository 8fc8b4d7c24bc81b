"""Process pools that stop at once on Ctrl-C (``reproduce``, ``sweep``).

:class:`concurrent.futures.ProcessPoolExecutor` has no public way to end
running workers, and its ``shutdown`` waits for them.  A command that is
interrupted must stop now and leave no process behind, so:

* the workers ignore SIGINT (:func:`ignore_sigint` as the pool's
  initializer): Ctrl-C in a terminal reaches the whole process group, and
  only the parent should handle it;
* :func:`stop_pool` cancels the queued work, shuts the pool down without
  waiting and terminates its worker processes.

When the workers are terminated, the pool's manager thread marks the
pending futures as failed; on CPython 3.11 that raises
``InvalidStateError`` for futures already cancelled, which the thread
prints as a traceback.  :func:`stop_pool` installs a
:func:`threading.excepthook` that drops exactly that error, so an
interrupted command prints its one line and nothing else.
"""

import signal
import threading
from concurrent.futures import InvalidStateError

__all__ = ["ignore_sigint", "stop_pool"]

_previous_hook = None


def ignore_sigint():
    """Pool initializer: a worker ignores Ctrl-C (the parent handles it)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _quiet_hook(args):
    if issubclass(args.exc_type, InvalidStateError):
        return                  # a cancelled future of a stopped pool
    _previous_hook(args)


def stop_pool(pool, futures=()):
    """Stop a process pool now: cancel `futures` that have not started,
    shut the pool down without waiting, and terminate its workers.

    Parameters
    ----------
    pool : concurrent.futures.ProcessPoolExecutor
    futures : iterable of concurrent.futures.Future
        The futures submitted to `pool`.
    """
    global _previous_hook
    if _previous_hook is None:
        _previous_hook = threading.excepthook
        threading.excepthook = _quiet_hook
    for fut in futures:
        fut.cancel()
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
