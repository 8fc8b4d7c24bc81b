"""The command-line reference, ``docs/cli.md``, generated from the parser.

The page is ``windctl --help`` and ``windctl COMMAND --help`` of every
command (and of ``windctl wind turbulent``), at a fixed width of
:data:`WIDTH` columns, so that it is the same on every terminal; a test
checks that the committed page equals :func:`reference_markdown`.
Regenerate it with::

    python -m windctl.cli.reference > docs/cli.md
"""

import argparse
import functools
import sys

from . import build_parser

__all__ = ["WIDTH", "reference_markdown", "command_parsers"]

#: Columns of the help text in the reference.
WIDTH = 79


def command_parsers(parser):
    """Every command's parser, nested ones too, in the order of the help.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The ``windctl`` parser (:func:`windctl.cli.build_parser`).

    Returns
    -------
    parsers : list of (str, argparse.ArgumentParser)
        The command (``"run"``, ``"wind turbulent"``) and its parser.
    """
    found = []

    def walk(p, prefix):
        for action in p._actions:   # argparse has no public accessor
            if isinstance(action, argparse._SubParsersAction):
                for name, child in action.choices.items():
                    command = f"{prefix} {name}".strip()
                    found.append((command, child))
                    walk(child, command)
    walk(parser, "")
    return found


def _help(parser):
    parser.formatter_class = functools.partial(argparse.HelpFormatter,
                                               width=WIDTH)
    return parser.format_help().rstrip() + "\n"


def reference_markdown(parser=None):
    """The command-line reference as Markdown (str).

    Parameters
    ----------
    parser : argparse.ArgumentParser, optional
        Default: a new :func:`windctl.cli.build_parser` (its formatters are
        set to :data:`WIDTH` columns).
    """
    parser = build_parser() if parser is None else parser
    lines = [
        "# Command-line reference",
        "",
        "Generated from the parser (`windctl COMMAND --help` of every "
        "command) by `python -m windctl.cli.reference > docs/cli.md`; "
        "`tests/test_cli_reference.py` checks that this page is what the "
        "parser prints. No option takes an abbreviation: write each "
        "option in full.",
        "",
        "Every failure is one line on stderr, `windctl COMMAND: error: "
        "...`, and an exit status: 2 for bad input, 1 for a file or an "
        "internal error, 130 for Ctrl-C, 141 for a closed pipe "
        "([input errors](input-errors.md)).",
        "",
        "## windctl",
        "",
        "```text",
        _help(parser).rstrip(),
        "```",
        "",
    ]
    for command, p in command_parsers(parser):
        lines += [f"## windctl {command}", "", "```text",
                  _help(p).rstrip(), "```", ""]
    return "\n".join(lines)


if __name__ == "__main__":      # pragma: no cover
    sys.stdout.write(reference_markdown())
