"""Running tasks on a process pool or an executor, with a progress bar,
and process pools that stop at once on Ctrl-C (``reproduce``, ``sweep``,
``compare``).

:func:`run_tasks` runs a list of tasks in this process, on a process pool
of its own, or on any :mod:`concurrent.futures` executor (Dask's
``Client.get_executor()`` for a cluster).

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
import sys
import threading
from concurrent.futures import (InvalidStateError, ProcessPoolExecutor,
                                as_completed)

from ..config import default, jobs as config_jobs

__all__ = ["ignore_sigint", "stop_pool", "run_tasks", "worker_count"]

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


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


class _LineBar:
    """Progress without tqdm: a line on stderr at every tenth of the runs
    (``progress=True``)."""

    def __init__(self, total, desc):
        self.total, self.desc, self.done, self.shown = total, desc, 0, 0

    def update(self, n):
        self.done += n
        tenth = (10 * self.done) // max(self.total, 1)
        if tenth > self.shown:
            self.shown = tenth
            print(f"{self.desc}: {self.done}/{self.total}", file=sys.stderr,
                  flush=True)

    def close(self):
        pass


def _progress_bar(total, progress, desc):
    if progress is False:
        return _NoBar()
    try:
        from tqdm.auto import tqdm
    except ImportError:         # optional: lines only when asked for
        return _LineBar(total, desc) if progress else _NoBar()
    # progress=None: tqdm shows the bar only on a terminal
    return tqdm(total=total, unit="run", desc=desc,
                disable=None if progress is None else False)


def worker_count(executor, jobs):
    """The number of workers that run the tasks: `jobs` (for an executor,
    the number of its workers as the caller states it), or the number of
    cores.

    Examples
    --------
    >>> windctl.studies.runner.worker_count(None, 3)
    3
    """
    return config_jobs(jobs)


def run_tasks(tasks, worker, executor=None, jobs=None, progress=None,
              callback=None, desc="runs"):
    """Run ``worker(task)`` for every task; the concatenated results.

    Parameters
    ----------
    tasks : list of tuple
        The tasks; the last item of each is the sequence of runs it holds
        (counted by the progress bar).
    worker : callable
        ``worker(task) -> [(index, row), ...]``, picklable for a pool.
    executor : concurrent.futures.Executor, optional
        Where the tasks run (not shut down); default a
        ``ProcessPoolExecutor`` of `jobs` workers, closed at the end.
    jobs : int, optional
        Workers of the default pool (default
        ``windctl.config.defaults["study.jobs"]``: one per core); 1 and no
        `executor` runs the tasks in this process.
    progress : bool, optional
        Progress bar (tqdm, if installed): True, False, or None (default:
        ``windctl.config.defaults["progress"]``, None: on a terminal).
    callback : callable, optional
        Called with each item a worker returned, as the tasks finish.
    desc : str
        The progress bar's label.

    Returns
    -------
    out : list
        The items the workers returned, in the order they finished.

    On Ctrl-C or any error the queued tasks are cancelled and an own pool
    is stopped at once (:func:`stop_pool`).
    """
    total = sum(len(t[-1]) for t in tasks)
    bar = _progress_bar(total, default("progress", progress), desc)
    jobs = config_jobs(jobs) if executor is None else jobs
    out = []

    def done(items, n):
        out.extend(items)
        if callback is not None:
            for item in items:
                callback(item)
        bar.update(n)
    try:
        if executor is None and jobs == 1:
            for t in tasks:
                done(worker(t), len(t[-1]))
            return out
        own = executor is None
        pool = ProcessPoolExecutor(max_workers=jobs,
                                   initializer=ignore_sigint) \
            if own else executor
        futures = {}
        try:
            futures = {pool.submit(worker, t): len(t[-1]) for t in tasks}
            for f in as_completed(futures):
                done(f.result(), futures[f])
        except BaseException:       # Ctrl-C, a broken pool: stop promptly
            if own:
                stop_pool(pool, futures)
            else:
                for f in futures:
                    f.cancel()
            raise
        if own:
            pool.shutdown()
        return out
    finally:
        bar.close()
