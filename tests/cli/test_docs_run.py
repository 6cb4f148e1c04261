"""The examples of docs/orchestration.md run as written (with shorter stop times and the test
session's FMU folder for fmus/): its first Python example, and its scenario file."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from aresi_cosim.orchestrator.cli import main

DOC = Path(__file__).resolve().parents[2] / "docs" / "orchestration.md"


def blocks(kind: str) -> list[str]:
    return re.findall(rf"```{kind}\n(.*?)```", DOC.read_text(), re.S)


def test_the_first_python_example_runs(fmu_dir, monkeypatch, tmp_path):
    from aresi_cosim.fmus import build
    from aresi_cosim.orchestrator.aresi.runs import runner
    from aresi_cosim.orchestrator.aresi.system import builds
    code = blocks("python")[0]
    code = re.sub(r"stop_time=\d+(\.\d*)?", "stop_time=31.0", code)  # past the event at 30 s, not to 120 s
    code = code.replace('"fmus/', f'"{fmu_dir}/')
    monkeypatch.chdir(tmp_path)
    # the FMUs the example flies by default are the session's (the checkout's fmus/ stays as it is)
    for module in (build, builds, runner):
        monkeypatch.setattr(module, "default_fmu_dir", lambda: fmu_dir)
    scope: dict = {}
    exec(compile(code, str(DOC), "exec"), scope)  # noqa: S102 -- the project's own documentation
    res = scope["res"]  # the last run of the example: the SSP system's
    assert res.time[-1] == pytest.approx(31.0) and set(res.columns) == {"vehicle.altitude", "vehicle.mach"}


def test_the_scenario_file_example_runs(fmu_dir, tmp_path):
    toml = blocks("toml")[0]
    toml = re.sub(r"^stop_time = [\d.]+", "stop_time = 31.0", toml, flags=re.M)
    path = tmp_path / "my.toml"
    path.write_text(toml)
    out = tmp_path / "out"
    assert main(["run", str(path), "--fmu-dir", str(fmu_dir), "--no-plots", "--quiet", "--out", str(out)]) == 0
    import json
    s = json.loads((out / "summary.json").read_text())
    assert s["components"]["rcs"]["file"] == "AresiRCSDegraded.fmu"
    assert s["events"] == [{"time_s": 30.0, "target": "rcs.T_disturbance", "value": -600.0}]


def test_the_results_folder_example_runs(monkeypatch, tmp_path):
    """The second Python example reads results/nominal back: made here by `aresi run` (1 s)."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", "nominal", "--backend", "inprocess", "--stop-time", "1", "--no-plots", "--quiet",
                 "--out", "results/nominal"]) == 0
    scope: dict = {}
    exec(compile(blocks("python")[1], str(DOC), "exec"), scope)  # noqa: S102 -- the project's own documentation
    assert scope["df"].attrs["units"]["vehicle.altitude"] == "ft" and len(scope["arr"]) == 101
    assert (tmp_path / "run.mat").stat().st_size > 1000


def _commands() -> list[tuple[str, list[str]]]:
    """Every `aresi ...` line of the shell blocks of README.md and docs/, as (file, argv)."""
    import shlex
    root = DOC.parents[1]
    out = []
    for path in [root / "README.md", *sorted((root / "docs").glob("*.md"))]:
        for block in re.findall(r"```bash\n(.*?)```", path.read_text(), re.S):
            for line in block.splitlines():
                line = line.split("#", 1)[0].strip()
                for part in line.split("&&"):
                    words = shlex.split(part.strip())
                    if words and words[0] == "aresi":
                        out.append((path.name, words[1:]))
    return out


def test_every_command_of_the_docs_shell_blocks_is_one_the_cli_takes():
    """Each parses with the command line's own parser (a renamed option or command fails here), and
    names what exists: an analysis, a shipped dispersion spec."""
    from aresi_cosim.orchestrator.aresi.analyses import ANALYSES
    from aresi_cosim.orchestrator.cli import build_parser
    commands = _commands()
    assert len(commands) >= 14, commands
    parser = build_parser()
    for where, argv in commands:
        args = parser.parse_args(argv)
        if argv[0] == "analyze":
            assert args.analysis in ANALYSES, (where, argv)
        if argv[0] == "montecarlo" and argv[1] not in ("rerun", "scaling") and not argv[1].endswith(".toml"):
            from aresi_cosim.orchestrator.aresi.montecarlo.spec import shipped_specs
            assert argv[1] in shipped_specs(), (where, argv)
