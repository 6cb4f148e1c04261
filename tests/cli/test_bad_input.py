"""Every command given bad input (issue 10): one line that names the file, option or item at
fault, exit status 2, no traceback, and no results left behind that look complete."""

from __future__ import annotations

import re
from pathlib import Path
import zipfile

import pytest

from aresi_cosim.orchestrator.cli import main
from tests.badinput.variants import fmu_variant


@pytest.fixture(scope="module")
def files(fmu_dir, tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    rcs = fmu_dir / "AresiRCS.fmu"
    f = {"dir": d, "rcs": rcs, "ssp": fmu_dir / "AresI.ssp", "fmu_dir": fmu_dir}
    f["fmi1"] = fmu_variant(rcs, d / "Fmi1.fmu", lambda x: x.replace(b'fmiVersion="2.0"', b'fmiVersion="1.0"'))
    f["fmi3"] = fmu_variant(rcs, d / "Fmi3.fmu", lambda x: x.replace(b'fmiVersion="2.0"', b'fmiVersion="3.0"'))
    f["me"] = fmu_variant(rcs, d / "ModelExchange.fmu", 
                      lambda x: re.sub(rb"<CoSimulation[^>]*>", b'<ModelExchange modelIdentifier="AresiRCS"/>', x))
    (d / "NotZip.fmu").write_text("this is not an FMU")
    f["notzip"] = d / "NotZip.fmu"
    with zipfile.ZipFile(d / "NoDescription.fmu", "w") as z:
        z.writestr("binaries/linux64/x.so", b"")
    f["nomd"] = d / "NoDescription.fmu"
    (d / "broken.toml").write_text("stop_time = [1, \n")
    (d / "binary.toml").write_bytes(b"\xff\xfe\x00garbage\x80")
    (d / "adir.toml").mkdir()
    (d / "unknown_key.toml").write_text('description = "x"\nstop_tme = 10\n')
    (d / "bad.ssd").write_text("<ssd:SystemStructureDescription")
    (d / "empty.ssp").write_bytes(b"PK\x05\x06" + b"\0" * 18)  # a valid, empty zip
    (d / "spec.toml").write_text('scenario = "nominal"\n[[dispersion]]\nset = "vehicle.bogus"\ndist = "uniform"\n'
                                 'low = 0.9\nhigh = 1.1\n')
    return f


def _cases():
    run = ["run", "nominal", "--stop-time", "1"]
    return [
        # (id, argv with {placeholders}, regex the one line must match)
        ("unknown-scenario", ["run", "no-such-scenario"], r"no-such-scenario"),
        ("missing-toml", ["run", "{dir}/missing.toml"], r"missing\.toml"),
        ("malformed-toml", ["run", "{dir}/broken.toml"], r"broken\.toml"),
        ("binary-toml", ["run", "{dir}/binary.toml"], r"binary\.toml"),
        ("directory-as-file", ["run", "{dir}/adir.toml"], r"adir\.toml"),
        ("unknown-scenario-key", ["run", "{dir}/unknown_key.toml"], r"unknown_key\.toml.*stop_tme"),
        ("unknown-option", run + ["--bogus"], r"--bogus"),
        ("bad-choice", run + ["--algorithm", "euler"], r"--algorithm.*euler"),
        ("unknown-role", run + ["--set", "engine={rcs}"], r"engine"),
        ("swap-missing-fmu", run + ["--set", "rcs={dir}/missing.fmu"], r"missing\.fmu"),
        ("swap-fmi1", run + ["--set", "rcs={fmi1}"], r"Fmi1\.fmu: FMI 1\.0 FMU"),
        ("swap-fmi3", run + ["--set", "rcs={fmi3}"], r"Fmi3\.fmu: invalid modelDescription\.xml \("),
        ("swap-model-exchange", run + ["--set", "rcs={me}"], r"ModelExchange\.fmu: model-exchange-only"),
        ("swap-not-a-zip", run + ["--set", "rcs={notzip}"], r"NotZip\.fmu: not a readable FMU archive"),
        ("swap-no-description", run + ["--set", "rcs={nomd}"], r"NoDescription\.fmu: not an FMU"),
        ("unknown-instance", run + ["--param", "engine.x=1"], r"engine"),
        ("unknown-variable", run + ["--param", "vehicle.no_such=1"], r"vehicle.*no_such"),
        ("param-not-a-number", run + ["--param", "vehicle.thrust_scale=abc"], r"thrust_scale.*abc"),
        ("param-nan", run + ["--param", "vehicle.thrust_scale=nan"], r"vehicle\.thrust_scale.*(finite|nan)"),
        ("param-inf", run + ["--param", "vehicle.thrust_scale=inf"], r"vehicle\.thrust_scale.*(finite|inf)"),
        ("param-out-of-range", run + ["--param", "vehicle.inertia_scale=-1"], r"inertia_scale"),
        ("negative-damping", run + ["--param", "flex.zeta=-0.1"], r"zeta"),
        ("zero-step", run + ["--step", "0"], r"--step"),
        ("negative-step", run + ["--step", "-0.01"], r"--step"),
        ("stop-before-start", ["run", "nominal", "--stop-time", "-5"], r"--stop-time"),
        ("stop-nan", ["run", "nominal", "--stop-time", "nan"], r"--stop-time"),
        ("step-timeout-negative", run + ["--step-timeout", "-1"], r"step.timeout"),
        ("fmu-dir-is-a-file", run + ["--fmu-dir", "{rcs}"], r"AresiRCS\.fmu: not a folder"),
        ("ssp-missing", ["run", "--ssp", "{dir}/missing.ssp"], r"missing\.ssp"),
        ("ssp-malformed-ssd", ["run", "--ssp", "{dir}/bad.ssd"], r"bad\.ssd"),
        ("ssp-empty-archive", ["run", "--ssp", "{dir}/empty.ssp"], r"empty\.ssp.*SystemStructure\.ssd"),
        ("ssp-stop-before-start", ["run", "--ssp", "{ssp}", "--stop-time", "-1"], r"--stop-time"),
        ("ssp-with-param", ["run", "--ssp", "{ssp}", "--param", "vehicle.x=1"], r"--param"),
        ("describe-missing", ["describe", "{dir}/missing.fmu"], r"missing\.fmu"),
        ("describe-not-a-zip", ["describe", "{notzip}"], r"NotZip\.fmu"),
        ("bench-stop-before-start", ["bench", "--stop-time", "-1"], r"--stop-time"),
        ("bench-zero-repeats", ["bench", "--repeats", "0"], r"--repeats"),
        ("montecarlo-missing-spec", ["montecarlo", "{dir}/missing.toml", "--runs", "2", "--out", "{dir}/mc"],
         r"missing\.toml"),
        ("montecarlo-bad-spec", ["montecarlo", "{dir}/spec.toml", "--runs", "2", "--out", "{dir}/mc2"],
         r"spec\.toml.*bogus"),
        ("montecarlo-zero-runs", ["montecarlo", "{dir}/spec.toml", "--runs", "0", "--out", "{dir}/mc3"], r"--runs"),
        ("montecarlo-rerun-missing", ["montecarlo", "rerun", "{dir}/nocampaign", "--index", "0"], r"nocampaign"),
        ("montecarlo-scaling-stop", ["montecarlo", "scaling", "--stop-time", "-1"], r"--stop-time"),
        ("analyze-unknown", ["analyze", "nosuch"], r"nosuch"),
        ("unknown-command", ["frobnicate"], r"frobnicate"),
    ]


@pytest.mark.parametrize("case", _cases(), ids=lambda c: c[0])
def test_bad_input_gives_one_line_naming_the_item(case, files, tmp_path, capsys):
    _, argv, pattern = case
    argv = [a.format(**{k: str(v) for k, v in files.items()}) for a in argv]
    out = tmp_path / "out"
    if argv[0] == "run":
        argv += ["--out", str(out), "--no-plots"]
        if "--ssp" not in argv and "--fmu-dir" not in argv:
            argv += ["--fmu-dir", str(files["fmu_dir"])]  # a fresh clone has no fmus/ built
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse's own errors exit from inside main
        rc = exc.code
    err = [ln for ln in capsys.readouterr().err.strip().splitlines() if not ln.startswith("running ")]
    assert rc == 2, err
    assert len(err) == 1, err
    assert err[0].startswith("aresi") and ": error: " in err[0] and "Traceback" not in err[0]
    assert re.search(pattern, err[0]), err[0]
    assert not (out / "summary.json").exists() and not (out / "results.csv").exists()


@pytest.mark.parametrize("backend", ["fmu", "inprocess"])
def test_a_vehicle_that_comes_down_ends_the_run_with_the_altitude_named(backend, fmu_dir, tmp_path, capsys):
    """20 % thrust cannot lift the vehicle: it falls from the pad (322 ft) and the vehicle refuses the
    step that takes it below the ground; the run keeps its results up to there."""
    import json
    out = tmp_path / "fall"
    rc = main(["run", "nominal", "--param", "vehicle.thrust_scale=0.2", "--stop-time", "20", "--backend", backend,
               "--fmu-dir", str(fmu_dir), "--out", str(out), "--no-plots", "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, err
    m = re.search(r"altitude = (-?[\d.]+) ft at t = ([\d.]+) s is below the ground \(0 ft geodetic\)", err[0])
    assert m, err[0]
    assert m.group(1).startswith("-") and -20.0 < float(m.group(1)) <= 0.0  # printed to 0.1 ft
    # free fall from 322 ft with 20 % thrust: about 0.66 g net down, so roughly sqrt(2 * 322 / 21) = 5.5 s
    assert 3.0 < float(m.group(2)) < 8.0
    s = json.loads((out / "summary.json").read_text())
    assert s["complete"] is False and "below the ground" in s["error"]
    assert s["stop_time_s"] == pytest.approx(float(m.group(2)) - 0.01)


def test_a_fault_of_ours_is_not_dressed_as_a_user_error(monkeypatch, tmp_path, capsys):
    """A bug (here a ZeroDivisionError inside the runner) gives exit 1 and one line that calls it a
    bug and names the file holding its traceback; a user error would give exit 2."""
    from aresi_cosim.orchestrator.aresi.runs import runner

    def broken(*a, **k):
        return 1 / 0
    monkeypatch.setattr(runner, "make_slaves", broken)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    rc = main(["run", "nominal", "--backend", "inprocess", "--out", str(tmp_path / "out"), "--no-plots"])
    err = [ln for ln in capsys.readouterr().err.strip().splitlines() if not ln.startswith("running ")]
    assert rc == 1 and len(err) == 1, err
    assert err[0].startswith("aresi: internal error: ZeroDivisionError: division by zero -- a bug in aresi-cosim")
    log = Path(re.search(r"the traceback is in (\S+)", err[0]).group(1))
    assert log.is_file() and "ZeroDivisionError" in log.read_text() and "Traceback" in log.read_text()
