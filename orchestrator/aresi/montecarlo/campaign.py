"""A campaign: every run a full co-simulation through the FMUs in a Dask worker process.

The client persists each finished run as DIR/runs/run_NNNNNN.json (written to a temporary name and
renamed, so a file is whole or absent), records a failed run with its error and parameters, and at
the end writes DIR/runs.csv (one row per run), DIR/statistics.json and the plots. Started again on
the same DIR with the same spec and seed, it skips the runs already on disk. The FMUs travel to the
workers as bytes (scattered once), so workers need the package installed, not this file system.

Only the model fails a run ("failed", recorded, counted). A run that did not finish for a reason
outside the model (a worker lost, the scheduler lost, no memory, a full disk) is not flown: no
record, not counted, flown by the next start; the campaign then writes no statistics and raises
CampaignIncomplete, which says what happened.
"""

from __future__ import annotations

import asyncio
import hashlib
import json
import os
import time
from pathlib import Path
from typing import Any

from ...cosim.archive import PrivateDir
from ...cosim.outdir import lock_folder, make_folder
from ...cosim.errors import MissingFile

# CampaignError, MAX_RUNS and the checks are this module's API too
from .request import MAX_RUNS, Campaign, CampaignError, check_scheduler, check_seed  # noqa: F401
from .spec import Spec, load_spec


class CampaignIncomplete(Exception):
    """Runs not flown for a reason outside the model; the runs flown are kept, the next start flies the rest."""

    def __init__(self, out: Path, flown: int, total: int, reasons: list[str]):
        self.out, self.flown, self.total, self.reasons = out, flown, total, reasons
        why = "; ".join(reasons[:2]) + (f"; and {len(reasons) - 2} more reasons" if len(reasons) > 2 else "")
        super().__init__(f"{total - flown} of {total} runs not flown ({why}); the {flown} flown are kept in "
                         f"{out}/runs and no statistics were written: run the same command again to fly the rest")


# Raised inside a run by the machine, not the model: the run is not flown (retried, then left to the
# next start), never recorded as a failure of the vehicle.
def _environmental(exc: BaseException) -> bool:
    from ...cosim.errors import UserError
    return isinstance(exc, (MemoryError, OSError)) and not isinstance(exc, UserError)


def _why_not_flown(exc: BaseException, client) -> str:
    """One phrase for a run whose task did not come back."""
    name = type(exc).__name__
    text = " ".join(str(exc).split())[:160]
    if name == "KilledWorker":
        return "a Dask worker died while flying it, on every try (KilledWorker)"
    reason = str(getattr(exc, "reason", "") or "")  # distributed's FutureCancelledError says why
    if "scheduler" in reason or (client is not None and
                                 getattr(client, "status", "running") not in ("running", "connecting")):
        return f"the Dask scheduler was lost ({name}: {reason or 'connection closed'})"
    if "cancel" in name.lower():
        return f"its task was cancelled ({name}: {reason or 'no reason given'})"
    return f"on the worker: {name}{': ' + text if text else ''}"


def _atomic_json(path: Path, obj) -> None:
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(json.dumps(obj, indent=1, allow_nan=False) + "\n")
    os.replace(tmp, path)


def fmu_blobs(spec: Spec, fmu_dir: Path) -> dict:
    """{file name: bytes} of the FMUs the spec's scenario uses."""
    from ..system.names import is_path
    from ..system.catalogue import ROLES, WRAPPERS
    from ..system.scenarios import get_scenario
    sc = get_scenario(spec.scenario)
    names = {sc.components.get(r, WRAPPERS[r][1]) for r in ROLES}
    out = {}
    for n in sorted(names):
        p = Path(n) if is_path(n) else Path(fmu_dir) / f"{n}.fmu"
        if not p.is_file():
            raise MissingFile(f"{p}: no such FMU (named by the scenario {spec.scenario!r})")
        out[p.name] = p.read_bytes()
    return out


_CACHE: dict = {}


def _worker_fmu_dir(blobs: dict) -> Path:
    """The FMUs written once per worker process (per set of FMU contents), into a private folder
    that the process removes at exit and the next one sweeps if the process was killed."""
    key = hashlib.sha256(b"".join(hashlib.sha256(b).digest() for _, b in sorted(blobs.items()))).hexdigest()[:16]
    d = _CACHE.get(key)
    if d is None:
        d = Path(PrivateDir("mcfmus").name)
        for name, data in blobs.items():
            (d / name).write_bytes(data)
        _CACHE[key] = d
    return d


def run_one(spec: Spec, seed: int, index: int, blobs: dict, timeseries_dir: str | None = None) -> dict:
    """Run `index` of the campaign; never raises for a failed simulation: it returns the record."""
    from ..runs.runner import run
    from ..runs.results import summary_of
    params = spec.draw(seed, index)
    rec = {"index": index, "seed": seed, "parameters": params, "status": "ok", "error": None, "summary": None}
    t0 = time.perf_counter()
    try:
        fmu_dir = _worker_fmu_dir(blobs)
        # the parent checked and sent these FMUs: a worker runs them as they are
        res = run(spec.scenario, overrides=params, stop_time=spec.stop_time, backend="fmu", fmu_dir=fmu_dir,
                  build_missing=False, overrides_from=f"{spec.file}: run {index}'s draw of")
        s = summary_of(res)
        s.pop("units", None)
        rec["summary"] = s
        if timeseries_dir:
            import numpy as np
            keys = list(res.columns)
            data = np.column_stack([res.time] + [res.columns[k] for k in keys])
            p = Path(timeseries_dir) / f"run_{index:06d}.csv"
            np.savetxt(str(p) + ".part", data, delimiter=",", header=",".join(["time"] + keys), comments="",
                       fmt="%.10g")
            os.replace(str(p) + ".part", p)
    except BaseException as exc:  # noqa: BLE001 -- a failed run is a result, recorded with its message
        if isinstance(exc, (KeyboardInterrupt, SystemExit)) or _environmental(exc):
            raise
        rec["status"] = "failed"
        rec["error"] = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
        partial = getattr(exc, "partial_results", None)
        if partial is not None and len(partial.time):
            rec["failed_at_s"] = float(partial.time[-1])
    rec["wall_time_s"] = time.perf_counter() - t0
    return rec


def _read_record(p: Path) -> dict | None:
    """A run record, or None if it is damaged: not whole JSON, or not a record of the run its name says."""
    try:
        r = json.loads(p.read_text())
        if not isinstance(r, dict) or r.get("status") not in ("ok", "failed") or \
                p.name != f"run_{int(r['index']):06d}.json" or (r["status"] == "ok") != isinstance(r.get("summary"), dict):
            return None
        return r
    except (ValueError, KeyError, TypeError, OSError):
        return None


def _load_done(runs_dir: Path) -> dict:
    done = {}
    for p in runs_dir.glob("run_*.json"):
        r = _read_record(p)
        if r is None:
            p.unlink(missing_ok=True)  # a damaged record is run again, never half-read
        elif r["status"] == "failed" and str(r.get("error") or "").startswith("worker: "):
            pass  # an older version recorded a lost worker as a failed run: it was never flown; fly it
        else:
            done[int(r["index"])] = r
    return done


def read_campaign(out: Path) -> dict:
    """campaign.json of a campaign folder, checked; CampaignError names the file otherwise."""
    mpath = out / "campaign.json"
    if not mpath.is_file():
        raise CampaignError(f"{out}: no campaign.json; not a campaign folder")
    try:
        meta = json.loads(mpath.read_text())
        if not isinstance(meta, dict) or not isinstance(meta.get("spec"), str) or \
                not isinstance(meta.get("seed"), int) or not isinstance(meta.get("spec_digest"), str):
            raise ValueError("expected spec, seed and spec_digest")
    except (ValueError, UnicodeDecodeError) as exc:
        raise CampaignError(f"{mpath}: damaged ({' '.join(str(exc).split())[:120]}); it describes the campaign "
                            "in this folder: restore it, or start the campaign in a new --out") from None
    except OSError as exc:
        raise CampaignError(f"{mpath}: cannot read ({exc.strerror})") from None
    return meta


def prepare_dir(out: Path, spec: Spec, seed: int) -> Path:
    make_folder(out, error=CampaignError)
    meta = {"spec_file": str(spec.file), "spec_digest": spec.digest, "seed": seed, "spec": spec.text,
            "scenario_digest": spec.scenario_digest}
    mpath = out / "campaign.json"
    if mpath.exists():
        old = read_campaign(out)
        if old.get("spec_digest") != spec.digest or old.get("seed") != seed:
            raise CampaignError(f"{out}: holds a campaign with another spec or seed (seed {old.get('seed')}); "
                                "use another --out, or the same spec and --seed to resume")
        if old.get("scenario_digest") != spec.scenario_digest:
            why = ("was begun without a record of its scenario" if "scenario_digest" not in old else
                   f"flew the scenario {spec.scenario} as it was before it was changed")
            raise CampaignError(f"{out}: the campaign there {why}; resuming would mix runs of two scenarios in one "
                                "campaign: use another --out")
    else:
        _atomic_json(mpath, meta)
    (out / "runs").mkdir(exist_ok=True)
    if spec.timeseries:
        (out / "timeseries").mkdir(exist_ok=True)
    return out / "runs"


def run_campaign(spec: Campaign | Any, runs: int | None = None, out=None, /, **options) -> dict:
    """Run (or resume) the campaign `Campaign.of(spec, runs, out, **options)` (or a Campaign given
    whole); returns the statistics."""
    req = spec if isinstance(spec, Campaign) and runs is None and out is None and not options \
        else Campaign.of(spec, runs, out, **options)
    loaded = load_spec(req.spec)
    lock_fd = lock_folder(make_folder(req.out, error=CampaignError))  # one campaign writes a folder at a time
    try:
        runs_dir = prepare_dir(req.out, loaded, req.seed)
        return _campaign(req, loaded, runs_dir)
    finally:
        os.close(lock_fd)


def _campaign(req: Campaign, spec: Spec, runs_dir: Path) -> dict:
    from dask.distributed import Client, LocalCluster, as_completed

    from ..system.builds import fmus_ready
    from .stats import statistics, write_outputs

    runs, out, seed, progress, client = req.runs, req.out, req.seed, req.progress, req.client

    done = _load_done(runs_dir)
    beyond = sorted(i for i in done if i >= runs)
    if beyond:
        raise CampaignError(f"{out}: holds runs up to run {beyond[-1]} ({len(done)} in all); --runs {runs} would "
                            f"leave {len(beyond)} of them out of the statistics: give --runs {beyond[-1] + 1} or "
                            "more, or another --out")
    todo = [i for i in range(runs) if i not in done]
    blobs = fmu_blobs(spec, fmus_ready(req.fmu_dir))
    own = client is None
    cluster = None
    if own:
        if req.scheduler:
            try:
                client = Client(req.scheduler, timeout=10)
            except (OSError, TimeoutError) as exc:
                why = " ".join(str(exc).split())[:160]
                raise CampaignError(f"--scheduler {req.scheduler}: cannot reach it ({why})") from None
        else:
            n = req.workers or os.cpu_count() or 1
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0")
            client = Client(cluster)
    if req.on_client is not None and todo:
        req.on_client(client)
    t0 = time.perf_counter()
    failed = sum(1 for r in done.values() if r["status"] != "ok")
    not_flown: dict = {}  # reason -> number of runs
    try:
        if todo:
            # One future for the whole dict: scattering the dict itself would use its keys (the file
            # names) as Dask keys, shared with any other campaign on the same client, whose release
            # would then take this campaign's data with it ("lost dependencies").
            blob_f = client.scatter([blobs], broadcast=True, hash=False)[0]
            ts = str(out / "timeseries") if spec.timeseries else None
            # retries: a worker process that dies (not an FMU error, which run_one records itself) gets
            # the run once more elsewhere; if that fails too the run is not flown (left for the next start).
            futs = client.map(run_one, [spec] * len(todo), [seed] * len(todo), todo, [blob_f] * len(todo),
                              [ts] * len(todo), pure=False, retries=1)
            index_of = {f.key: i for f, i in zip(futs, todo)}
            for k, fut in enumerate(as_completed(futs), 1):
                i = index_of[fut.key]
                try:
                    rec = fut.result()
                except (Exception, asyncio.CancelledError) as exc:  # noqa: BLE001 -- the machine, not the model
                    reason = _why_not_flown(exc, client)
                    not_flown[reason] = not_flown.get(reason, 0) + 1
                    continue
                path = runs_dir / f"run_{i:06d}.json"
                try:
                    _atomic_json(path, rec)
                except OSError as exc:
                    path.with_name(path.name + ".part").unlink(missing_ok=True)
                    not_flown[f"cannot write {path}: {exc.strerror or exc}"] = 1
                    client.cancel(futs)  # a full disk takes every later record too: stop here
                    break
                done[i] = rec
                failed += rec["status"] != "ok"
                if progress is not None:
                    progress(len(done), failed, runs, k / (time.perf_counter() - t0))
    finally:
        if own:
            _close_quietly(client, cluster, lost=bool(not_flown))
    if not_flown or len(done) < runs:
        reasons = [f"{r}: {n} run{'s' if n != 1 else ''}" for r, n in not_flown.items()] or ["not all came back"]
        raise CampaignIncomplete(out, sum(1 for i in done if i < runs), runs, reasons)
    records = [done[i] for i in sorted(done) if i < runs]
    stats = statistics(records, spec)
    stats["wall_time_s"] = time.perf_counter() - t0
    stats["ran_now"] = len(todo)
    write_outputs(out, records, stats, spec, plots=req.plots)
    return stats


def _close_quietly(client, cluster, lost: bool) -> None:
    """Close our client (and cluster); after a lost scheduler, distributed logs each failed reconnect as
    an ERROR with a traceback: the campaign has said what happened in one line, so those are held back."""
    import logging
    log = logging.getLogger("distributed.client")
    level = log.level
    if lost:
        log.setLevel(logging.CRITICAL)
    try:
        client.close()
        if cluster is not None:
            cluster.close()
    finally:
        log.setLevel(level)


def rerun(out, index: int, fmu_dir=None) -> tuple[dict, dict | None]:
    """Run `index` of the campaign in DIR again, alone, here; (new record, stored record or None)."""
    from ..system.builds import fmus_ready
    out = Path(out)
    if isinstance(index, bool) or not isinstance(index, int) or index < 0:
        raise CampaignError(f"--index {index}: a run index >= 0")
    meta = read_campaign(out)
    with PrivateDir("spec") as tmp:
        (Path(tmp) / "spec.toml").write_text(meta["spec"])
        spec = load_spec(Path(tmp) / "spec.toml")
    spec.file = Path(meta["spec_file"])
    rec = run_one(spec, int(meta["seed"]), index, fmu_blobs(spec, fmus_ready(fmu_dir)))
    stored = out / "runs" / f"run_{index:06d}.json"
    return rec, (_read_record(stored) if stored.is_file() else None)  # read only: rerun changes nothing


def same_result(a: dict, b: dict) -> bool:
    """Records equal in what the simulation decides (not in wall time)."""
    def strip(r):
        r = json.loads(json.dumps(r))
        r.pop("wall_time_s", None)
        if r.get("summary"):
            r["summary"].pop("wall_time_s", None)
            r["summary"].pop("variant", None)  # how the run was asked for (its parameters are compared)
        return r
    return strip(a) == strip(b)
