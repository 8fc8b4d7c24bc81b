"""The README and the task pages under docs/: every ```python block runs as
written, and every relative link points to a file of the repository.

Each page's blocks run in order in one namespace (a page is one session),
in a temporary folder (examples may write files).  A block that needs an
optional package names it on the line before the block, as
``<!-- needs: rosco -->``; without the package that block is skipped (the
page's other blocks still run).  The generated reports under docs/
(``windctl reproduce``, ``windctl envelope``, ``windctl compare --paper``,
``windctl compare --structure full --report``, ``windctl envelope
--structure full``)
hold no Python blocks; their numbers are checked by the tests of the
commands that write them.
"""

import importlib.util
import pathlib
import re

import pytest


ROOT = pathlib.Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"(?:<!-- needs: ([\w, .-]+) -->\n)?```python\n(.*?)```",
                   flags=re.S)
# [text](target) and [text]: target; not images of remote pages
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)|^\[[^\]]+\]:\s*(\S+)", re.M)


def _name(page):
    return page.relative_to(ROOT).as_posix()


def blocks(page):
    """[(needs, source)] of the page's python blocks, in order."""
    return [([m.strip() for m in needs.split(",")] if needs else [], src)
            for needs, src in BLOCK.findall(page.read_text(encoding="utf-8"))]


PAGES_WITH_CODE = [p for p in PAGES if blocks(p)]


def test_readme_is_short_and_has_three_examples():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 130
    assert len(blocks(ROOT / "README.md")) == 3


def test_every_task_page_has_examples():
    generated = {"reproduction.md", "turbulent-comparison.md", "envelope.md",
                 "structural-loads.md", "envelope-structure.md",
                 "input-errors.md", "cli.md"}
    for page in (ROOT / "docs").glob("*.md"):
        if page.name not in generated:
            assert blocks(page), f"{_name(page)} has no python example"


@pytest.mark.parametrize("page", PAGES_WITH_CODE, ids=_name)
def test_page_examples_run(page, tmp_path, monkeypatch, own_presets):
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__docs__"}
    skipped = []
    for i, (needs, src) in enumerate(blocks(page)):
        missing = [m for m in needs if importlib.util.find_spec(m) is None]
        if missing:
            skipped.append((i, missing))
            continue
        exec(compile(src, f"{_name(page)}[python block {i}]", "exec"),
             namespace)
    if skipped:
        pytest.skip(f"blocks not run without {skipped}")


def links(page):
    text = page.read_text(encoding="utf-8")
    text = re.sub(r"```.*?```", "", text, flags=re.S)     # not in code
    for a, b in LINK.findall(text):
        target = a or b
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue                                    # URL or anchor
        yield target.split("#")[0]


@pytest.mark.parametrize("page", PAGES, ids=_name)
def test_relative_links_exist(page):
    bad = []
    for target in links(page):
        path = (page.parent / target).resolve()
        if not path.exists():
            bad.append(target)
    assert not bad, f"{_name(page)}: links to missing files {bad}"
