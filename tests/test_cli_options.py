"""The options shared by the commands: no abbreviation is taken."""

import argparse

import pytest

from windctl.cli import build_parser, main


def all_parsers(parser, name="windctl"):
    """The top parser and every command's parser, nested ones too."""
    found = [(name, parser)]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub, child in action.choices.items():
                found += all_parsers(child, f"{name} {sub}")
    return found


def test_no_parser_allows_abbreviations():
    parsers = all_parsers(build_parser())
    assert len(parsers) == 12          # windctl, 10 commands, wind turbulent
    assert [name for name, p in parsers if p.allow_abbrev] == []


def test_wind_is_not_taken_as_wind_mean(capsys, monkeypatch):
    ran = []
    monkeypatch.setattr("windctl.cli.runs.run_scenario",
                        lambda *a, **k: ran.append(a))
    # --wind is its own option (a wind file), never --wind-mean
    status = main(["run", "turbulent", "--wind", "8"])
    err = capsys.readouterr().err
    assert status == 2 and ran == []
    assert err == ("windctl run: error: give a scenario ('turbulent') or "
                   "--wind FILE, not both\n")


@pytest.mark.parametrize("argv", [
    ["--vers"],
    ["operating-points", "--v-m", "8"],
    ["schedule", "--turb", "paper-600kw"],
    ["tune", "--loop", "pitch-speed", "--wind", "14", "--meth", "simc"],
    ["run", "low-wind", "--dur", "10"],
    ["reproduce", "--no-ex"],
    ["envelope", "--rep", "-"],
    ["sweep", "low-wind", "--var", "dt=0.05", "--out", "s.csv"],
    ["compare", "--seed", "2"],             # --seeds
    ["wind", "turbulent", "--mean", "8", "--class", "B", "--seed", "0",
     "--duration", "10", "--dt", "0.1", "--csv", "w.csv", "--rotor", "c"],
])
def test_an_abbreviation_is_refused(argv, capsys):
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err.splitlines()[-1]
    assert info.value.code == 2
    assert "unrecognized arguments: " in err or "required" in err, err
