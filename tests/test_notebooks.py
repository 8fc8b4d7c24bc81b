"""Every notebook in notebooks/ runs from a clean kernel, headless.

Each notebook is executed with nbclient in a fresh ``python3`` kernel whose
working directory is a temporary folder (nothing is written into the
repository) and whose ``PYTHONPATH`` starts with the repository root, so
that the kernel imports the windctl under test whether it is installed
(``pip install -e .``) or not (``PYTHONPATH=.``).  Any error in a cell fails
the test.  The notebooks are stored without outputs; that is checked too.
"""

import os
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))

#: Largest time one cell may take (s); the slowest cells run a sweep of
#: 169 runs of 600 s on the fast engine, or three 600 s runs of a
#: home-made block on python-control (≈ 5–10 s each on a 2-core machine).
CELL_TIMEOUT = 300


def _kernel_env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [str(ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
    # the notebook's own backend (inline), as a user gets it; Agg set for
    # the test process would make plt.show() warn
    env.pop("MPLBACKEND", None)
    return env


def test_there_are_notebooks():
    names = [nb.name for nb in NOTEBOOKS]
    assert names == ["01_reproduce_paper.ipynb",
                     "02_ziegler_nichols_tuning.ipynb",
                     "03_custom_block_diagram.ipynb",
                     "04_fault_accommodation.ipynb",
                     "05_gain_sweep.ipynb",
                     "06_nrel5mw_envelope.ipynb",
                     "07_turbulent_comparison.ipynb",
                     "08_structure_and_loads.ipynb"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code
    assert all(c.outputs == [] and c.execution_count is None for c in code)
    first = nb.cells[0]
    assert first.cell_type == "markdown" and "Run time" in first.source


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs_without_error(path, tmp_path):
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=CELL_TIMEOUT, kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}})
    t0 = time.perf_counter()
    client.execute(env=_kernel_env())        # raises CellExecutionError
    elapsed = time.perf_counter() - t0
    print(f"{path.name}: {elapsed:.1f} s")
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(c.execution_count for c in code)
    errors = [o for c in code for o in c.outputs if o.output_type == "error"]
    assert errors == []
    # no warnings or tracebacks printed to stderr
    stderr = [o.text for c in code for o in c.outputs
              if o.output_type == "stream" and o.name == "stderr"]
    assert stderr == []
    # every figure was rendered
    figures = [o for c in code for o in c.outputs
               if "image/png" in o.get("data", {})]
    assert figures
    assert list(tmp_path.iterdir()) == []       # and nothing was saved
