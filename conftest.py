"""pytest configuration: headless plotting and the doctest namespace."""

import os
import subprocess
import sys
from importlib import metadata

os.environ.setdefault("MPLBACKEND", "Agg")

# Bytecode caches: the suite starts many Python processes (the xdist
# workers, process pools, Dask workers, CLI subprocesses).
# Where PYTHONDONTWRITEBYTECODE is set and the packages were installed
# without their bytecode (the README's `pip install --no-compile`), each of
# them would compile every module it imports again, ≈ 4-6 s of CPU a
# process; the suite lets Python write its caches as it does by default,
# so each module is compiled once.
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
sys.dont_write_bytecode = False

import numpy as np  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _doctest_namespace(doctest_namespace):
    import windctl
    doctest_namespace.update(windctl=windctl, np=np)


@pytest.fixture
def own_presets():
    """The controller presets a test registers (a docs page, a notebook)
    are removed after it, so that no other test in this process meets
    them."""
    from windctl.studies import scenarios
    before = set(scenarios.CONTROLLERS)
    yield
    for key in set(scenarios.CONTROLLERS) - before:
        scenarios.unregister_controller(key)


@pytest.fixture(scope="session")
def dask_cluster():
    """A local Dask cluster of two worker processes, shared by the tests
    of the studies on Dask (they are one xdist group, so one worker
    starts it once)."""
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                       processes=True,
                                       dashboard_address=":0")
    try:
        yield cluster
    finally:
        cluster.close()


#: Tests of many seconds each (a notebook, a README block, a reproduce
#: run): collected first, so that under pytest-xdist they start first and
#: the short tests fill the other workers; the workers then end together.
_LONG_FIRST = (
    "tests/test_readme.py::test_readme_example_runs",
    "tests/test_notebooks.py::test_notebook_runs_without_error",
    "tests/test_report.py::test_reproduce_writes_only_under_out",
    "tests/test_cli.py::test_broken_pipe_is_silent",
)


def _have_rosco():
    """True if the rosco package (ROSCO's compiled controller) imports."""
    try:
        import rosco  # noqa: F401
    except ImportError:
        return False
    return True


def pytest_collection_modifyitems(config, items):
    # tests marked rosco need ROSCO's library: skipped without the package
    if not _have_rosco():
        skip = pytest.mark.skip(reason="the rosco package is not installed")
        for item in items:
            if item.get_closest_marker("rosco"):
                item.add_marker(skip)
    # a stable sort: the order within each part is the collected order;
    # then the xdist groups (one worker each, their shared fixtures
    # computed once), then the rest
    def rank(item):
        if item.nodeid.startswith(_LONG_FIRST):
            return 0
        return 1 if item.get_closest_marker("xdist_group") else 2
    items.sort(key=rank)


def pytest_configure(config):
    # with numba, compile the fast engine's kernels once in the controlling
    # process (they go to numba's on-disk cache), before the xdist workers,
    # process pools and Dask workers start: otherwise each
    # of those that starts before the cache exists compiles them again
    # (≈ 10-20 s of CPU each in a fresh clone); with a warm cache this only
    # loads it (≈ 1 s)
    if hasattr(config, "workerinput") or config.getoption("collectonly"):
        return
    from windctl import kernels
    if not kernels.numba_available():
        return
    # the envelope kernel compiles in a second process meanwhile (the two
    # compilations are independent: ≈ 8 s and ≈ 5 s of one core each)
    envelope = subprocess.Popen(
        [sys.executable, "-c", _WARM_ENVELOPE], stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)
    try:
        from windctl.studies.scenarios import run_scenario
        run_scenario("low-wind", "ip", engine="fast", duration=1.0)
        run_scenario("low-wind", "pi", engine="fast", duration=1.0,
                     low_wind_pitch="optimal")
        run_scenario("high-wind", "ip", engine="fast", duration=1.0)
    except Exception:       # a broken engine: its tests say what is wrong
        pass
    envelope.wait()


_WARM_ENVELOPE = """
from windctl.studies.envelope import run_envelope
for turbine in ("paper-600kw", "nrel-5mw"):     # analytic, table Cp
    run_envelope("rated-crossing", "baseline", turbine, engine="fast",
                 duration=20.0)
"""


def _children(pid):
    """The child processes of `pid` (Linux: /proc; empty elsewhere)."""
    from pathlib import Path
    kids = set()
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            kids |= {int(x) for x in (task / "children").read_text().split()}
        except OSError:
            pass
    return kids


@pytest.fixture
def wait_for_workers():
    """``wait(pid, n=2, timeout=60)``: until the command `pid` has `n`
    child processes (its pool's workers) and they have had ``settle`` s to
    start their runs; where /proc cannot tell (not Linux), ``fallback`` s.
    Returns the children found."""
    import time

    def wait(pid, n=2, timeout=60.0, settle=0.5, fallback=4.0):
        if not os.path.exists(f"/proc/{pid}/task"):
            time.sleep(fallback)
            return set()
        deadline = time.monotonic() + timeout
        kids = _children(pid)
        while time.monotonic() < deadline and len(kids) < n:
            time.sleep(0.1)
            kids = _children(pid)
        time.sleep(settle)
        return kids
    return wait


@pytest.fixture
def iea15_file(tmp_path):
    """A windctl turbine file of the IEA-15-240-RWT written from ROSCO's
    data (its DISCON.IN and Cp table, `turbine_file_from_discon_in`; cut-in
    3 m/s, below the table's λ range at ω_min) in `tmp_path`; the test is
    skipped without the rosco package."""
    try:
        root = metadata.distribution("rosco").locate_file(
            "Examples/Test_Cases/IEA-15-240-RWT")
    except metadata.PackageNotFoundError:
        pytest.skip("the rosco package is not installed")
    from windctl.design.discon_in import turbine_file_from_discon_in
    case = os.path.join(os.fspath(root), "IEA-15-240-RWT-Monopile")
    return turbine_file_from_discon_in(
        os.path.join(case, "IEA-15-240-RWT-Monopile_DISCON.IN"),
        tmp_path / "iea-15mw.toml", name="iea-15mw")
