"""Monte Carlo campaigns on Dask: reproducibility, resume, failures recorded, statistics."""

from __future__ import annotations

import json
import math
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

pytest.importorskip("dask.distributed")

from aresi_cosim.orchestrator.aresi.montecarlo.campaign import rerun, run_campaign, same_result  # noqa: E402
from aresi_cosim.orchestrator.aresi.montecarlo.spec import SpecError, load_spec  # noqa: E402
from aresi_cosim.orchestrator.aresi.montecarlo.stats import wilson  # noqa: E402

pytestmark = pytest.mark.slow  # Monte Carlo campaigns of flights on Dask

SPEC = """scenario = "nominal"
stop_time = {stop}
[[dispersion]]
set = "vehicle.thrust_scale"
dist = "uniform"
low = {lo}
high = 1.05
[[dispersion]]
set = "flex.zeta"
dist = "normal"
mean = 0.005
std = 0.001
low = 0.0025
high = 0.01
[[dispersion]]
set = "vehicle.euler0_2"
dist = "normal"
mean = 0.0
std = 0.002
offset = true
"""


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cl, \
            Client(cl) as c:
        yield c


def spec_file(tmp_path, stop=1.5, lo=0.95, name="spec.toml"):
    p = tmp_path / name
    p.write_text(SPEC.format(stop=stop, lo=lo))
    return p


def records(out):
    return {json.loads(p.read_text())["index"]: json.loads(p.read_text()) for p in (Path(out) / "runs").glob("*.json")}


def test_draws_depend_only_on_seed_and_index(tmp_path):
    s = load_spec(spec_file(tmp_path))
    assert s.draw(3, 5) == s.draw(3, 5)
    assert s.draw(3, 5) != s.draw(3, 6) and s.draw(3, 5) != s.draw(4, 5)
    d = s.draw(3, 5)
    assert 0.95 <= d["vehicle"]["thrust_scale"] <= 1.05 and 0.0025 <= d["flex"]["zeta"] <= 0.01
    # an offset draw is added to the parameter's nominal value
    from aresi_cosim.components.vehicle.interface import VEHICLE
    assert abs(d["vehicle"]["euler0_2"] - VEHICLE.by_name["euler0_2"].start) < 0.02


def test_reproducible_and_rerun_alone_equals_the_campaign(tmp_path, fmu_dir, client):
    spec = spec_file(tmp_path)
    run_campaign(spec, 4, tmp_path / "a", seed=11, fmu_dir=fmu_dir, client=client)
    run_campaign(spec, 4, tmp_path / "b", seed=11, fmu_dir=fmu_dir, client=client)
    run_campaign(spec, 4, tmp_path / "c", seed=12, fmu_dir=fmu_dir, client=client)
    a, b, c = records(tmp_path / "a"), records(tmp_path / "b"), records(tmp_path / "c")
    assert sorted(a) == [0, 1, 2, 3]
    assert all(same_result(a[i], b[i]) for i in a)
    assert all(a[i]["parameters"] != c[i]["parameters"] for i in a)
    assert all(a[i]["summary"]["altitude_final_ft"] != c[i]["summary"]["altitude_final_ft"] for i in a)
    new, stored = rerun(tmp_path / "a", 2, fmu_dir=fmu_dir)  # alone, in this process, no Dask
    assert same_result(new, stored)


def test_rerun_prints_the_dispersed_inputs_with_their_units(tmp_path, fmu_dir, client, capsys):
    from aresi_cosim.orchestrator.cli import main
    run_campaign(spec_file(tmp_path, stop=1.0), 2, tmp_path / "a", seed=3, fmu_dir=fmu_dir, client=client)
    capsys.readouterr()
    assert main(["montecarlo", "rerun", str(tmp_path / "a"), "--index", "1", "--fmu-dir", str(fmu_dir)]) == 0
    shown = json.loads(capsys.readouterr().out)
    assert shown["parameter_units"] == {"vehicle.thrust_scale": "1", "flex.zeta": "1", "vehicle.euler0_2": "rad"}
    assert set(shown["parameters"]["vehicle"]) == {"thrust_scale", "euler0_2"}


def test_interrupted_campaign_resumes_with_every_run_exactly_once(tmp_path, fmu_dir):
    spec = spec_file(tmp_path, stop=3.0)
    out = tmp_path / "camp"
    cmd = [sys.executable, "-m", "aresi_cosim", "montecarlo", str(spec), "--runs", "8", "--workers", "1",
           "--seed", "5", "--out", str(out), "--fmu-dir", str(fmu_dir), "--quiet"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 240
    while time.time() < deadline and proc.poll() is None:
        if len(list((out / "runs").glob("run_*.json"))) >= 2:
            break
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    first = records(out)
    assert proc.returncode == 2 and "Traceback" not in err and "resume" in err, err[-500:]
    assert 2 <= len(first) < 8
    stats = run_campaign(spec, 8, out, seed=5, fmu_dir=fmu_dir, workers=1)
    assert stats["ran_now"] == 8 - len(first)
    allr = records(out)
    assert sorted(allr) == list(range(8))
    rows = (out / "runs.csv").read_text().strip().splitlines()[1:]
    assert sorted(int(r.split(",")[0]) for r in rows) == list(range(8))
    for i, r in first.items():  # what was kept was not run again
        assert allr[i] == r


def test_a_run_whose_fmu_refuses_its_draw_is_recorded_and_the_campaign_finishes(tmp_path, fmu_dir, client):
    """The pulsed RCS's own parameter `authority` (declared 0 to 1) is known only to its FMU, so the spec
    cannot check a draw up to 1.5 when it is read: each run whose draw is above 1 is refused before it
    starts (naming the run and the rule), is recorded as failed, and the campaign goes on."""
    spec = tmp_path / "spec.toml"
    spec.write_text('scenario = "degraded-rcs"\nstop_time = 1.0\n[[dispersion]]\nset = "rcs.authority"\n'
                    'dist = "uniform"\nlow = 0.5\nhigh = 1.5\n')
    stats = run_campaign(spec, 6, tmp_path / "f", seed=3, fmu_dir=fmu_dir, client=client)
    rec = records(tmp_path / "f")
    assert sorted(rec) == list(range(6))
    bad = [r for r in rec.values() if r["status"] == "failed"]
    good = [r for r in rec.values() if r["status"] == "ok"]
    assert bad and good
    for r in bad:
        assert r["parameters"]["rcs"]["authority"] > 1.0 and r["summary"] is None
        assert f"run {r['index']}'s draw of rcs.authority=" in r["error"] and "above its declared maximum 1" in r["error"]
    for r in good:
        assert r["parameters"]["rcs"]["authority"] <= 1.0
    assert stats["failed"] == len(bad) and {f["index"] for f in stats["failed_runs"]} == {r["index"] for r in bad}


def test_statistics_match_a_computation_from_the_persisted_runs(tmp_path, fmu_dir, client):
    spec = spec_file(tmp_path, stop=1.0)
    out = tmp_path / "s"
    stats = run_campaign(spec, 8, out, seed=9, fmu_dir=fmu_dir, client=client)
    on_disk = json.loads((out / "statistics.json").read_text())
    rec = records(out)
    q = np.array([rec[i]["summary"]["max_qbar_psf"] for i in sorted(rec)])
    s = on_disk["outputs"]["max_qbar_psf"]
    assert s["n"] == 8 and s["mean"] == pytest.approx(q.mean(), rel=1e-12)
    assert s["p50"] == pytest.approx(np.median(q), rel=1e-12)
    assert s["p95"] == pytest.approx(np.sort(q)[6] + 0.65 * (np.sort(q)[7] - np.sort(q)[6]), rel=1e-12)
    assert on_disk["loss_of_control"]["count"] == sum(r["summary"]["loss_of_control"] for r in rec.values())
    assert stats["runs"] == 8 and (out / "histograms.png").stat().st_size > 0 and (out / "scatter.png").exists()


@pytest.mark.parametrize("k, n", [(0, 8), (3, 20), (20, 20)])
def test_wilson_interval_solves_its_defining_equation(k, n):
    z = 1.959963984540054
    p_hat = k / n
    f = lambda p: abs(p - p_hat) - z * math.sqrt(p * (1 - p) / n)  # noqa: E731
    lo, hi = wilson(k, n)
    want_lo = 0.0 if k == 0 else brentq(f, 1e-12, p_hat - 1e-9)
    want_hi = 1.0 if k == n else brentq(f, p_hat + 1e-9, 1 - 1e-12)
    assert lo == pytest.approx(want_lo, abs=1e-9) and hi == pytest.approx(want_hi, abs=1e-9)


@pytest.mark.parametrize("text, msg", [
    ('[[dispersion]]\nset = "vehicle.nope"\ndist = "uniform"\nlow = 0\nhigh = 1', "vehicle has no parameter 'nope'"),
    ('[[dispersion]]\nset = "vehicle.thrust_scale"\ndist = "beta"', "use 'uniform' or 'normal'"),
    ('[[dispersion]]\nset = "vehicle.thrust_scale"\ndist = "uniform"\nlow = 2\nhigh = 1', "low must be below high"),
    ('scenario = "nowhere"\n[[dispersion]]\nset = "vehicle.thrust_scale"\ndist = "uniform"\nlow = 0\nhigh = 1',
     "unknown scenario"),
    ("runs = 3", "unknown key"),
])
def test_bad_specs_are_named(tmp_path, text, msg):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(SpecError, match=msg) as ei:
        load_spec(p)
    assert str(p) in str(ei.value)


def test_cli_refuses_another_campaign_in_the_same_folder(tmp_path, fmu_dir, capsys):
    from aresi_cosim.orchestrator.cli import main
    spec = spec_file(tmp_path, stop=0.5)
    assert main(["montecarlo", str(spec), "--runs", "1", "--workers", "1", "--out", str(tmp_path / "o"),
                 "--fmu-dir", str(fmu_dir), "--quiet"]) == 0
    assert main(["montecarlo", str(spec), "--runs", "1", "--seed", "2", "--out", str(tmp_path / "o"),
                 "--fmu-dir", str(fmu_dir), "--quiet"]) == 2
    assert "another spec or seed" in capsys.readouterr().err


def _ok(spec, seed, index):
    return {"index": index, "seed": seed, "parameters": spec.draw(seed, index), "status": "ok", "error": None,
            "summary": {"loss_of_control": False, "max_qbar_psf": 700.0 + index}, "wall_time_s": 0.0}


@pytest.fixture
def threads_client():
    """A threads-only cluster, so that the task function can be replaced here (no FMU is run)."""
    from dask.distributed import Client, LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cl, \
            Client(cl) as c:
        yield c


def test_a_run_lost_to_the_machine_is_not_flown_and_a_resume_flies_it(tmp_path, fmu_dir, monkeypatch,
                                                                      threads_client):
    """A task that dies outside the model (out of memory, say) is retried once, then left not flown: no
    record, no statistics, CampaignIncomplete naming the reason; the next start flies it alone."""
    from aresi_cosim.orchestrator.aresi.montecarlo import campaign
    log = tmp_path / "calls.txt"  # the task function reaches the workers as a copy: count in a file

    def dies(spec, seed, index, blobs, ts=None):
        with open(log, "a") as f:
            f.write(f"{index}\n")
        if index == 1:
            raise MemoryError("worker ran out of memory")
        return _ok(spec, seed, index)
    monkeypatch.setattr(campaign, "run_one", dies)
    out = tmp_path / "w"
    with pytest.raises(campaign.CampaignIncomplete) as ei:
        run_campaign(spec_file(tmp_path), 3, out, seed=1, fmu_dir=fmu_dir, client=threads_client)
    msg = str(ei.value)
    assert "1 of 3 runs not flown" in msg and "MemoryError: worker ran out of memory" in msg and "\n" not in msg
    assert sorted(records(out)) == [0, 2] and log.read_text().split().count("1") == 2  # tried, retried once
    assert not (out / "statistics.json").exists() and not (out / "runs.csv").exists()

    monkeypatch.setattr(campaign, "run_one", lambda spec, seed, index, blobs, ts=None: _ok(spec, seed, index))
    stats = run_campaign(spec_file(tmp_path), 3, out, seed=1, fmu_dir=fmu_dir, client=threads_client)
    assert stats["ran_now"] == 1 and stats["runs"] == 3 and stats["failed"] == 0
    assert sorted(records(out)) == [0, 1, 2] and (out / "statistics.json").is_file()


def test_an_oserror_inside_a_run_is_the_machines_but_a_model_refusal_is_a_failed_run(tmp_path, fmu_dir):
    """run_one records what the model refuses; it lets the machine's errors (a full disk writing the
    FMU copies or the time series, no memory) reach Dask, which retries and then leaves the run not flown."""
    from aresi_cosim.orchestrator.aresi.montecarlo import campaign
    spec = load_spec(spec_file(tmp_path, stop=0.2))
    blobs = campaign.fmu_blobs(spec, fmu_dir)
    ts = tmp_path / "not-a-folder"
    ts.write_text("")
    with pytest.raises(OSError):
        campaign.run_one(spec, 1, 0, blobs, timeseries_dir=str(ts))
    bad = dict(blobs)
    bad["AresiVehicle.fmu"] = b"not a zip"
    rec = campaign.run_one(spec, 1, 0, bad)
    assert rec["status"] == "failed" and "AresiVehicle" in rec["error"], rec["error"]


def test_a_full_disk_stops_the_campaign_and_leaves_no_half_record(tmp_path, fmu_dir, monkeypatch, threads_client):
    import errno

    from aresi_cosim.orchestrator.aresi.montecarlo import campaign
    monkeypatch.setattr(campaign, "run_one", lambda spec, seed, index, blobs, ts=None: _ok(spec, seed, index))
    real = campaign._atomic_json
    writes = []

    def full(path, obj):
        writes.append(path.name)
        if len(writes) == 3:
            path.with_name(path.name + ".part").write_text("{")  # the temporary file, half written
            raise OSError(errno.ENOSPC, "No space left on device")
        real(path, obj)
    monkeypatch.setattr(campaign, "_atomic_json", full)
    out = tmp_path / "d"
    with pytest.raises(campaign.CampaignIncomplete, match="No space left on device") as ei:
        run_campaign(spec_file(tmp_path), 6, out, seed=1, fmu_dir=fmu_dir, client=threads_client)
    kept = records(out)
    assert len(kept) == 1 and f"{6 - 1} of 6 runs not flown" in str(ei.value)  # campaign.json, then 1 record
    assert not list((out / "runs").glob("*.part")) and not (out / "statistics.json").exists()


def test_fewer_runs_than_a_folder_holds_is_refused(tmp_path, fmu_dir, monkeypatch, threads_client):
    """--runs 3 into a 6-run folder would compute the statistics of half the campaign: refused, named."""
    from aresi_cosim.orchestrator.aresi.montecarlo import campaign
    monkeypatch.setattr(campaign, "run_one", lambda spec, seed, index, blobs, ts=None: _ok(spec, seed, index))
    out = tmp_path / "six"
    run_campaign(spec_file(tmp_path), 6, out, seed=1, fmu_dir=fmu_dir, client=threads_client)
    before = (out / "statistics.json").read_bytes()
    with pytest.raises(campaign.CampaignError, match=r"holds runs up to run 5 \(6 in all\); --runs 3 .*"
                                                      r"give --runs 6 or more"):
        run_campaign(spec_file(tmp_path), 3, out, seed=1, fmu_dir=fmu_dir, client=threads_client)
    assert (out / "statistics.json").read_bytes() == before
    assert run_campaign(spec_file(tmp_path), 6, out, seed=1, fmu_dir=fmu_dir, client=threads_client)["runs"] == 6


def test_a_lost_scheduler_ends_the_command_with_one_line_and_status_3_then_a_resume_finishes(tmp_path, fmu_dir):
    """A real scheduler and worker in their own processes; the scheduler is killed after the first
    record. The command says so in one line (no traceback), exits 3, writes no statistics; the same
    command on a new scheduler flies only the runs not flown."""
    import socket

    def free_port():
        with socket.socket() as s_:
            s_.bind(("127.0.0.1", 0))
            return s_.getsockname()[1]

    def cluster(port):
        bindir = Path(sys.executable).parent
        dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"] if not (bindir / "dask").exists() else \
            [str(bindir / "dask"), "scheduler"]
        sched = subprocess.Popen(dask + ["--host", "127.0.0.1", "--port", str(port), "--dashboard-address", ":0"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        worker = [sys.executable, "-m", "distributed.cli.dask_worker"] if not (bindir / "dask").exists() else \
            [str(bindir / "dask"), "worker"]
        work = subprocess.Popen(worker + [f"tcp://127.0.0.1:{port}", "--nworkers", "1", "--nthreads", "1"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return sched, work

    spec = spec_file(tmp_path, stop=20.0)
    out = tmp_path / "lost"
    port = free_port()
    sched, work = cluster(port)
    try:
        cmd = [sys.executable, "-m", "aresi_cosim", "montecarlo", str(spec), "--runs", "6", "--seed", "4",
               "--scheduler", f"tcp://127.0.0.1:{port}", "--out", str(out), "--fmu-dir", str(fmu_dir), "--quiet"]
        time.sleep(2)
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 240
        while time.time() < deadline and proc.poll() is None and not list(out.glob("runs/run_*.json")):
            time.sleep(0.1)
        sched.kill()
        _, err = proc.communicate(timeout=180)
    finally:
        for p_ in (sched, work):
            p_.kill()
            p_.wait()
    first = records(out)
    assert proc.returncode == 3, err[-800:]
    assert "Traceback" not in err and "the Dask scheduler was lost" in err and "run the same command again" in err
    assert len([ln for ln in err.splitlines() if ln.startswith("aresi:")]) == 1
    assert 1 <= len(first) < 6 and not (out / "statistics.json").exists()
    stats = run_campaign(spec, 6, out, seed=4, fmu_dir=fmu_dir, workers=1)
    assert stats["ran_now"] == 6 - len(first) and stats["runs"] == 6 and stats["failed"] == 0
    allr = records(out)
    assert sorted(allr) == list(range(6)) and all(allr[i] == r for i, r in first.items())


def test_a_workers_fmu_copies_are_removed_at_its_exit_and_swept_after_a_kill(tmp_path):
    """Each worker writes the campaign's FMUs once into a private folder: gone when the worker exits,
    and swept by the next process if the worker was killed."""
    code = ("import os, sys\n"
            "from aresi_cosim.orchestrator.aresi.montecarlo.campaign import _worker_fmu_dir\n"
            "d = _worker_fmu_dir({'A.fmu': b'x' * 1000})\n"
            "print(d, flush=True)\n"
            "os._exit(0) if sys.argv[1] == 'killed' else sys.exit(0)\n")
    from aresi_cosim.orchestrator.cosim.archive import sweep_stale
    for mode in ("exits", "killed"):
        done = subprocess.run([sys.executable, "-c", code, mode], capture_output=True, text=True, timeout=120)
        d = Path(done.stdout.strip())
        assert done.returncode == 0 and d.name.startswith("aresi-mcfmus-"), done.stderr
        if mode == "exits":
            assert not d.exists()
        else:
            assert (d / "A.fmu").is_file()  # os._exit runs no exit handler, as a killed worker
            assert str(d) in sweep_stale(force=True)
            assert not d.exists()


def test_one_campaign_request_whichever_way_it_is_given(tmp_path, fmu_dir, monkeypatch, threads_client):
    """run_campaign(spec, runs, out, **options) and run_campaign(Campaign(...)) fly the same campaign; a
    request is checked when it is made, before any folder is touched; a misspelt option names itself."""
    from aresi_cosim.orchestrator.aresi.montecarlo import campaign
    from aresi_cosim.orchestrator.aresi.montecarlo.request import Campaign, CampaignError
    monkeypatch.setattr(campaign, "run_one", lambda spec, seed, index, blobs, ts=None: _ok(spec, seed, index))
    spec = spec_file(tmp_path)
    a = run_campaign(spec, 3, tmp_path / "a", seed=4, fmu_dir=fmu_dir, client=threads_client, plots=False)
    req = Campaign(spec, 3, tmp_path / "b", seed=4, fmu_dir=fmu_dir, client=threads_client, plots=False)
    b = run_campaign(req)
    assert a["runs"] == b["runs"] == 3 and records(tmp_path / "a") == records(tmp_path / "b")
    c = run_campaign(req.changed(seed=5, out=tmp_path / "c", plots=True))
    assert json.loads((tmp_path / "c" / "campaign.json").read_text())["seed"] == 5 and c["runs"] == 3
    # plots reached the writer
    assert (tmp_path / "c" / "histograms.png").is_file() and not (tmp_path / "b" / "histograms.png").exists()
    for bad, says in [({"runs": 0}, "--runs 0: at least one run"), ({"seed": -1}, "--seed -1"),
                      ({"workers": 0}, "--workers 0"), ({"scheduler": "nowhere"}, "--scheduler 'nowhere'")]:
        with pytest.raises(CampaignError, match=says):
            req.changed(out=tmp_path / "never", **bad)
    assert not (tmp_path / "never").exists()
    with pytest.raises(TypeError, match="'sead'.*did you mean 'seed'"):
        run_campaign(spec, 3, tmp_path / "d", sead=1)
