"""The command line as a new user meets it: --version, help for every option with its default,
--debug before or after the command, and a suggestion for a misspelt name."""

from __future__ import annotations

import argparse
from importlib.metadata import version

import pytest

from aresi_cosim.orchestrator.cli import build_parser, main


def test_version_names_the_package_and_its_version(capsys):
    with pytest.raises(SystemExit) as ei:
        main(["--version"])
    assert ei.value.code == 0
    assert capsys.readouterr().out.strip() == f"aresi-cosim {version('aresi-cosim')}"


def _subparsers():
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return action.choices


def test_every_option_of_every_command_has_help():
    missing = [f"{name} {a.option_strings or a.dest}" for name, sub in _subparsers().items() for a in sub._actions
               if not isinstance(a, argparse._HelpAction) and not a.help]
    assert missing == []


def test_help_shows_the_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "(default: jacobi)" in text and "(default: None)" not in text
    with pytest.raises(SystemExit):
        main(["bench", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "(default: 3)" in text and "(default: 120.0)" in text


@pytest.mark.parametrize("argv", [["--debug", "run", "nominal", "--stop-time", "0"],
                                  ["run", "nominal", "--stop-time", "0", "--debug"]])
def test_debug_shows_the_traceback_before_or_after_the_command(argv):
    from aresi_cosim.orchestrator.cosim.errors import UserError
    with pytest.raises(UserError, match="--stop-time 0"):
        main(argv)


@pytest.mark.parametrize("argv, suggestion", [
    (["run", "nomnal"], "(did you mean 'nominal'?)"),
    (["run", "nominal", "--set", "rsc=x.fmu"], "(did you mean 'rcs'?)"),
    (["run", "nominal", "--backend", "inprocess", "--param", "vehicel.thrust_scale=1"], "(did you mean 'vehicle'?)"),
    (["run", "nominal", "--backend", "inprocess", "--param", "vehicle.thrust_scal=1"],
     "(did you mean 'thrust_scale'?)"),
])
def test_a_misspelt_name_gets_a_suggestion(argv, suggestion, tmp_path, capsys):
    rc = main([*argv, "--out", str(tmp_path / "out"), "--no-plots"])
    err = [ln for ln in capsys.readouterr().err.strip().splitlines() if not ln.startswith("running ")]
    assert rc == 2 and len(err) == 1 and suggestion in err[0], err


def test_the_readme_names_every_shipped_scenario_and_command():
    """Docs that match the code: a scenario or a command added without a word in the README fails."""
    import re
    from pathlib import Path

    from aresi_cosim.orchestrator.aresi import shipped
    from aresi_cosim.orchestrator.cli import build_parser
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    missing = [n for n in shipped() if f"`{n}`" not in readme and f"`-{n.split('-', 2)[-1]}`" not in readme]
    assert missing == []
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    commands = [c for c in sub.choices if not re.search(rf"aresi {c}\b", readme)]
    assert commands == []
