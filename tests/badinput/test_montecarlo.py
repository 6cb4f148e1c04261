"""The bad-input matrix, Monte Carlo: dispersion specs, campaign options and campaign folders. Every
case is refused before a worker starts; a damaged run record is run again, never half-read."""

from __future__ import annotations

import json

import pytest

GOOD = '[[dispersion]]\nset = "vehicle.thrust_scale"\ndist = "uniform"\nlow = 0.99\nhigh = 1.01\n'

SPEC_CASES = [
    # (id, spec text, pattern); {f} is the spec's file name
    ("malformed", "[[dispersion]\n", r"{f}: malformed TOML"),
    ("unknown-key", 'runs = 3\n' + GOOD, r"{f}: unknown key\(s\) \['runs'\]"),
    ("no-dispersions", 'scenario = "nominal"\n', r"{f}: no \[\[dispersion\]\] entries"),
    ("dispersion-not-array", 'dispersion = 3\n', r"{f}: dispersion must be an array of tables"),
    ("unknown-scenario", 'scenario = "nominl"\n' + GOOD, r"{f}: scenario: unknown scenario 'nominl' \(did you mean"),
    ("stop-negative", 'stop_time = -1.0\n' + GOOD, r"{f}: stop_time must be positive"),
    ("stop-shorter-than-a-step", 'stop_time = 0.001\n' + GOOD, r"{f}: stop_time 0\.001 s is shorter than one step "
     r"of the scenario \(0\.01 s\)"),
    ("stop-string", 'stop_time = "1"\n' + GOOD, r"{f}: stop_time: '1' is not a finite number"),
    ("keep-not-list", 'keep = "mach_final"\n' + GOOD, r"{f}: keep must be a list"),
    ("keep-unknown", 'keep = ["mach_fnal"]\n' + GOOD, r"{f}: keep: 'mach_fnal' is not a summary output \(did you mean "
     r"'mach_final'"),
    ("timeseries-string", 'timeseries = "false"\n' + GOOD, r"{f}\.timeseries = 'false': expected true or false"),
    ("timeseries-number", 'timeseries = 0\n' + GOOD, r"timeseries = 0: expected true or false"),
    ("offset-string", GOOD + 'offset = "false"\n', r"dispersion\[0\]\.offset = 'false': expected true or false"),
    ("missing-dist", '[[dispersion]]\nset = "vehicle.thrust_scale"\n', r"dispersion\[0\]: needs set"),
    ("dist-unknown", GOOD.replace('"uniform"', '"lognormal"'), r"dist 'lognormal': use 'uniform' or 'normal'"),
    ("dist-a-number", GOOD.replace('"uniform"', '3'), r"dist 3: use 'uniform' or 'normal'"),
    ("set-a-number", GOOD.replace('"vehicle.thrust_scale"', '3'), r"dispersion\[0\]: set 3: expected"),
    ("set-unknown-role", GOOD.replace("vehicle.", "engine."), r"set 'engine\.thrust_scale': expected ROLE\.PARAMETER"),
    ("set-unknown-variable", GOOD.replace("thrust_scale", "thrust_scal"), r"vehicle has no parameter 'thrust_scal'"),
    ("set-an-output", GOOD.replace("thrust_scale", "altitude"), r"vehicle has no parameter 'altitude'"),
    ("set-an-integer", '[[dispersion]]\nset = "controller.mode"\ndist = "uniform"\nlow = 0.0\nhigh = 1.0\n',
     r"controller\.mode is an Integer; a uniform draw gives real numbers"),
    ("set-twice", GOOD + GOOD, r"dispersion\[1\]: vehicle\.thrust_scale is dispersed twice"),
    ("unknown-entry-key", GOOD + 'sigma = 1\n', r"dispersion\[0\]: unknown key\(s\) \['sigma'\]"),
    ("uniform-reversed", GOOD.replace("low = 0.99", "low = 1.5"), r"low must be below high"),
    ("uniform-string-bound", GOOD.replace("low = 0.99", 'low = "0.99"'), r"dispersion\[0\]\.low: '0\.99' is not"),
    ("uniform-missing-bound", GOOD.replace("low = 0.99\n", ""), r"dispersion\[0\]: a uniform dispersion needs low and high; low missing"),
    ("uniform-below-min", GOOD.replace("low = 0.99", "low = -0.5"),
     r"draws as low as -0\.5 go below vehicle\.thrust_scale's declared minimum 0"),
    ("normal-missing-std", '[[dispersion]]\nset = "vehicle.thrust_scale"\ndist = "normal"\nmean = 1.0\n',
     r"a normal dispersion needs std; std missing"),
    ("normal-zero-std", '[[dispersion]]\nset = "vehicle.thrust_scale"\ndist = "normal"\nmean = 1.0\nstd = 0.0\n',
     r"std must be positive"),
    ("normal-mean-outside", '[[dispersion]]\nset = "vehicle.thrust_scale"\ndist = "normal"\nmean = 1.0\nstd = 0.1\n'
     'low = 1.1\nhigh = 1.2\n', r"need low < mean < high"),
    ("normal-untruncated-below-min", '[[dispersion]]\nset = "vehicle.thrust_scale"\ndist = "normal"\nmean = 1.0\n'
     'std = 0.01\n', r"draws as low as -inf go below vehicle\.thrust_scale's declared minimum 0 \(truncate the normal"),
    ("offset-below-min", GOOD.replace("low = 0.99", "low = -1.5").replace("high = 1.01", "high = 0.01")
     + "offset = true\n", r"draws as low as -0\.5 \(the nominal 1 plus the offset\) go below vehicle\.thrust_scale's "
     r"declared minimum 0"),
    ("a-connected-input", '[[dispersion]]\nset = "vehicle.delta_y_cmd"\ndist = "uniform"\nlow = 0.0\nhigh = 0.01\n',
     r"vehicle\.delta_y_cmd is an input the Ares-I system connects"),
    ("normal-truncated-below-min", '[[dispersion]]\nset = "rcs.T_max"\ndist = "normal"\nmean = 1.0\nstd = 0.1\nlow = -1.0\n',
     r"draws as low as -1 go below rcs\.T_max's declared minimum 0"),
]


@pytest.mark.parametrize("case", SPEC_CASES, ids=lambda c: c[0])
def test_a_bad_dispersion_spec_is_one_line_naming_the_file_and_entry(case, refused, tmp_path):
    name, text, pattern = case
    spec = tmp_path / f"{name}.toml"
    spec.write_text(text)
    refused(["montecarlo", str(spec), "--runs", "2", "--out", "{out}"], pattern.replace("{f}", spec.name.replace(".", r"\.")),
            "absent")


def _spec(tmp_path):
    p = tmp_path / "good.toml"
    p.write_text('stop_time = 1.0\n' + GOOD)
    return str(p)


OPTION_CASES = [
    ("runs-zero", ["--runs", "0"], r"--runs 0: at least one run"),
    ("runs-negative", ["--runs", "-3"], r"--runs -3: at least one run"),
    ("runs-missing", [], r"give --runs N and --out DIR"),
    ("runs-not-a-number", ["--runs", "many"], r"--runs: invalid int value: 'many'"),
    ("seed-negative", ["--runs", "2", "--seed", "-1"], r"--seed -1: a whole number >= 0"),
    ("workers-zero", ["--runs", "2", "--workers", "0"], r"--workers 0: at least one worker"),
    ("workers-negative", ["--runs", "2", "--workers", "-1"], r"--workers -1: at least one worker"),
    ("scheduler-no-port", ["--runs", "2", "--scheduler", "tcp://localhost"],
     r"--scheduler 'tcp://localhost': expected an address with a port"),
    ("scheduler-junk", ["--runs", "2", "--scheduler", "not an address"], r"--scheduler 'not an address'"),
    ("missing-spec", ["--runs", "2"], r"missing\.toml: dispersion spec not found"),
]


@pytest.mark.parametrize("case", OPTION_CASES, ids=lambda c: c[0])
def test_a_bad_campaign_option_is_one_line(case, refused, tmp_path):
    name, extra, pattern = case
    spec = str(tmp_path / "missing.toml") if name == "missing-spec" else _spec(tmp_path)
    argv = ["montecarlo", spec, *extra] + (["--out", "{out}"] if name != "runs-missing" else [])
    refused(argv, pattern, "absent")


def test_out_naming_a_file(refused, tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    refused(["montecarlo", _spec(tmp_path), "--runs", "2", "--out", str(f)], r"--out .*afile: is a file, not a folder",
            "absent", out=tmp_path / "unused")
    assert f.read_text() == "x"


def test_a_campaign_folder_in_use_is_refused(refused, tmp_path):
    import fcntl
    import os
    out = tmp_path / "campaign"
    out.mkdir()
    fd = os.open(out / ".aresi.lock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        refused(["montecarlo", _spec(tmp_path), "--runs", "2", "--out", str(out)],
                r"another run is writing to this folder", "none", out=out)
    finally:
        os.close(fd)
    assert sorted(p.name for p in out.iterdir()) == [".aresi.lock"]  # no campaign.json written


DAMAGED = [
    ("not-json", "{ this is not json"),
    ("a-list", "[1, 2, 3]"),
    ("no-spec", json.dumps({"seed": 0, "spec_digest": "x"})),
    ("seed-a-string", json.dumps({"seed": "0", "spec_digest": "x", "spec": ""})),
    ("binary", "\udcff"),
]


def _campaign_with(tmp_path, text):
    out = tmp_path / "campaign"
    out.mkdir()
    (out / "campaign.json").write_text(text, errors="surrogateescape")
    (out / "runs").mkdir()
    return out


@pytest.mark.parametrize("case", DAMAGED, ids=lambda c: c[0])
def test_a_damaged_campaign_json_is_named_when_resuming(case, refused, tmp_path):
    out = _campaign_with(tmp_path, case[1])
    refused(["montecarlo", _spec(tmp_path), "--runs", "2", "--out", str(out)],
            r"campaign\.json: damaged \(.*\); it describes the campaign", "none", out=out)
    assert (out / "campaign.json").read_text(errors="surrogateescape") == case[1]


@pytest.mark.parametrize("case", DAMAGED, ids=lambda c: c[0])
def test_a_damaged_campaign_json_is_named_by_rerun(case, refused, tmp_path):
    out = _campaign_with(tmp_path, case[1])
    refused(["montecarlo", "rerun", str(out), "--index", "0"], r"campaign\.json: damaged", "none", out=out)


@pytest.mark.parametrize("case", [
    ("no-folder", ["{tmp}/nocampaign", "--index", "0"], r"nocampaign: no campaign\.json; not a campaign folder"),
    ("no-index", ["{tmp}/nocampaign"], r"usage `aresi montecarlo rerun DIR --index I`"),
    ("negative-index", ["{tmp}/nocampaign", "--index", "-1"], r"--index -1: a run index >= 0"),
    ("index-not-a-number", ["{tmp}/nocampaign", "--index", "one"], r"--index: invalid int value: 'one'"),
], ids=lambda c: c[0])
def test_bad_rerun_arguments(case, refused, tmp_path):
    _, extra, pattern = case
    refused(["montecarlo", "rerun", *[a.format(tmp=tmp_path) for a in extra]], pattern, "absent",
            out=tmp_path / "nocampaign")


@pytest.mark.parametrize("record", [
    "{ not json", "[]", '{"index": "x", "status": "ok"}', '{"index": 0}', '{"index": 0, "status": "fine"}',
    '{"index": 7, "status": "ok", "summary": {}}', '{"index": 0, "status": "ok", "summary": null}', "",
], ids=["not-json", "a-list", "index-not-a-number", "no-status", "unknown-status", "index-not-its-name",
        "ok-without-summary", "empty"])
def test_a_damaged_run_record_is_removed_to_be_run_again(record, tmp_path):
    from aresi_cosim.orchestrator.aresi.montecarlo.campaign import _load_done
    good = {"index": 1, "seed": 0, "parameters": {}, "status": "failed", "error": "x", "summary": None}
    (tmp_path / "run_000000.json").write_text(record)
    (tmp_path / "run_000001.json").write_text(json.dumps(good))
    done = _load_done(tmp_path)
    assert list(done) == [1] and done[1] == good
    assert not (tmp_path / "run_000000.json").exists()


def test_a_campaign_too_large_for_one_folder_is_one_line(refused, tmp_path):
    refused(["montecarlo", _spec(tmp_path), "--runs", "100000000", "--out", "{out}"],
            r"--runs 100000000: at most 1,000,000 runs in one campaign folder", "absent")


def test_resuming_after_the_scenario_was_edited_is_refused(tmp_path):
    """The spec's text is unchanged but the scenario file it names now flies 3 s: the campaign's runs
    at 2 s must not be mixed with new ones."""
    from aresi_cosim.orchestrator.aresi.montecarlo.campaign import CampaignError, prepare_dir
    from aresi_cosim.orchestrator.aresi.montecarlo.spec import load_spec
    sc = tmp_path / "mine.toml"
    sc.write_text('stop_time = 2.0\n')
    spec = tmp_path / "spec.toml"
    spec.write_text(f'scenario = "{sc}"\n' + GOOD)
    out = tmp_path / "campaign"
    prepare_dir(out, load_spec(spec), 0)
    prepare_dir(out, load_spec(spec), 0)  # unchanged: resumes
    sc.write_text('stop_time = 3.0\n')
    with pytest.raises(CampaignError, match=r"flew the scenario .*mine\.toml as it was before it was changed"):
        prepare_dir(out, load_spec(spec), 0)


@pytest.mark.slow
def test_a_campaign_whose_every_run_fails_exits_2(tmp_path, capsys, fmu_dir):
    """Every run fails (here each puts the vehicle's initial position inside the Earth, which the vehicle
    refuses when it initializes): the command says so in one line and exits 2, the records kept."""
    from aresi_cosim.orchestrator.cli import main

    from .conftest import one_line
    spec = tmp_path / "bad.toml"
    spec.write_text("stop_time = 0.05\n" + "".join(f'[[dispersion]]\nset = "vehicle.r0_eci_{c}"\ndist = "uniform"\n'
                                                   'low = 0.0\nhigh = 1.0\n' for c in "xyz"))
    out = tmp_path / "campaign"
    rc = main(["montecarlo", str(spec), "--runs", "2", "--workers", "1", "--out", str(out), "--fmu-dir", str(fmu_dir),
               "--quiet"])
    one_line(rc, capsys.readouterr().err, r"every one of the 2 runs failed \(the first: .*inside the Earth.*\); the "
             r"records are in")
    assert len(list((out / "runs").glob("run_*.json"))) == 2
