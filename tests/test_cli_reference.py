"""docs/cli.md is what the parser prints (it cannot drift)."""

import os

from windctl.cli import build_parser
from windctl.cli.reference import command_parsers, reference_markdown

PAGE = os.path.join(os.path.dirname(__file__), os.pardir, "docs", "cli.md")


def test_docs_cli_md_is_the_parsers_help():
    with open(PAGE, encoding="utf-8") as f:
        committed = f.read()
    assert committed == reference_markdown(), (
        "docs/cli.md is out of date: python -m windctl.cli.reference > "
        "docs/cli.md")


def test_every_command_has_its_section():
    text = reference_markdown()
    commands = [name for name, _ in command_parsers(build_parser())]
    assert commands == ["operating-points", "schedule", "tune", "modes",
                        "run",
                        "reproduce", "envelope", "sweep", "compare", "wind",
                        "wind turbulent"]
    for name in commands:
        assert f"\n## windctl {name}\n\n```text\nusage: windctl {name} " \
            in text
