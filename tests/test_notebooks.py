"""Every notebook in notebooks/ runs from a fresh IPython shell, headless.

Each notebook's code cells run in order in a new IPython shell (the
interpreter of a Jupyter kernel) inside the test process, so that the
notebook runs the windctl under test and the imports of python-control,
scipy and matplotlib are paid once for all eight.  The working directory is
a temporary folder (nothing is written into the repository); matplotlib
draws on its Agg canvas, and after each cell every open figure is drawn, as
Jupyter's inline backend does, then closed.  Any error in a cell fails the
test, and so does anything a cell writes to stderr or any warning it gives
under Python's default warning filters (what a kernel prints).  The
notebooks are stored without outputs; that is checked too.
"""

import sys
import time
import warnings
from pathlib import Path

import matplotlib
import pytest

nbformat = pytest.importorskip("nbformat")
interactiveshell = pytest.importorskip("IPython.core.interactiveshell")
capture = pytest.importorskip("IPython.utils.capture")
traitlets_config = pytest.importorskip("traitlets.config")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))

#: Python's default warning filters, as a kernel has them (DeprecationWarning
#: shown for code run in ``__main__``, that is the notebook's own cells)
_DEFAULT_FILTERS = (
    ("default", DeprecationWarning, "__main__"),
    ("ignore", DeprecationWarning, ""),
    ("ignore", PendingDeprecationWarning, ""),
    ("ignore", ImportWarning, ""),
    ("ignore", ResourceWarning, ""),
)


class _Shell(interactiveshell.InteractiveShell):
    """An IPython shell with no event loop to attach a GUI to."""

    def enable_gui(self, gui=None):
        pass


def _run_notebook(nb):
    """Run `nb`'s code cells in a fresh shell; returns (cells, figures):
    per code cell (source, success, stdout, stderr, warnings), and the
    number of figures drawn."""
    config = traitlets_config.Config()
    config.HistoryManager.enabled = False
    _Shell.clear_instance()
    shell = _Shell.instance(config=config)
    main = sys.modules.get("__main__")
    cells, figures = [], 0
    try:
        with matplotlib.rc_context(), warnings.catch_warnings(record=True) as caught:
            warnings.resetwarnings()
            for action, category, module in reversed(_DEFAULT_FILTERS):
                warnings.filterwarnings(action, category=category, module=module)
            for cell in nb.cells:
                if cell.cell_type != "code":
                    continue
                del caught[:]
                with capture.capture_output(display=False) as out:
                    result = shell.run_cell(cell.source, store_history=True)
                    for number in plt.get_fignums():
                        plt.figure(number).canvas.draw()
                        figures += 1
                    plt.close("all")
                cells.append((cell.source, result, out.stdout, out.stderr,
                              [str(w.message) for w in caught]))
                if not result.success:
                    break
    finally:
        plt.close("all")
        _Shell.clear_instance()
        if main is not None:
            sys.modules["__main__"] = main
    return cells, figures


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
def test_notebook_runs_without_error(path, tmp_path, monkeypatch,
                                     own_presets):
    nb = nbformat.read(path, as_version=4)
    monkeypatch.chdir(tmp_path)
    t0 = time.perf_counter()
    cells, figures = _run_notebook(nb)
    print(f"{path.name}: {time.perf_counter() - t0:.1f} s")
    code = [c for c in nb.cells if c.cell_type == "code"]
    failed = [(source, result.error_before_exec or result.error_in_exec)
              for source, result, *_ in cells if not result.success]
    assert failed == []
    assert len(cells) == len(code)
    # no warnings or tracebacks printed to stderr, no warning given
    assert [err for *_, err, _ in cells if err] == []
    assert [w for *_, w in cells if w] == []
    assert figures                               # figures were drawn
    assert list(tmp_path.iterdir()) == []       # and nothing was saved
