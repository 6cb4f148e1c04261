"""The campaign scaling benchmark: throughput with 1 and 2 local workers, same runs.

  aresi montecarlo scaling [--runs N] [--stop-time T] [--out FILE]

Each configuration runs the same N runs of the shipped Table 3.4 spec into a fresh folder; the
throughput is N over the campaign's wall time (cluster start-up excluded: it is started before
the clock; the campaign's figures are not drawn, being no part of running the runs), and the
parallel efficiency at 2 workers is throughput(2) / (2 * throughput(1)).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from ...cosim.archive import PrivateDir
from ..system.catalogue import NOMINAL_STOP_S

SPEC = Path(__file__).resolve().parent / "specs" / "table34.toml"


def scaling(runs: int = 8, stop: float | None = None, fmu_dir=None, progress=print) -> dict:
    from dask.distributed import Client, LocalCluster

    from .campaign import run_campaign
    text = SPEC.read_text()
    if stop is not None:
        text = text.replace('scenario = "nominal"', f'scenario = "nominal"\nstop_time = {float(stop)!r}', 1)
    out: dict = {"runs": runs, "stop_time_s": stop or NOMINAL_STOP_S, "spec": str(SPEC)}
    with PrivateDir("scaling") as tmp:
        spec = Path(tmp) / "spec.toml"
        spec.write_text(text)
        for k in (1, 2):
            progress(f"{k} worker(s): {runs} runs ...")
            with LocalCluster(n_workers=k, threads_per_worker=1, processes=True, dashboard_address=":0") as cl, \
                    Client(cl) as client:
                client.wait_for_workers(k)
                t0 = time.perf_counter()
                stats = run_campaign(spec, runs, Path(tmp) / f"w{k}", seed=7, fmu_dir=fmu_dir, client=client,
                                     plots=False)
                wall = time.perf_counter() - t0
            per_run = sorted(json.loads(p.read_text())["wall_time_s"] for p in (Path(tmp) / f"w{k}" / "runs").glob("*.json"))
            out[f"workers_{k}"] = {"wall_s": wall, "runs_per_min": 60.0 * runs / wall, "failed": stats["failed"],
                                   "median_run_wall_s": per_run[len(per_run) // 2]}
    t1, t2 = out["workers_1"]["wall_s"], out["workers_2"]["wall_s"]
    out["speedup_2"] = t1 / t2
    out["parallel_efficiency_2"] = t1 / (2.0 * t2)
    return out


def main(args) -> int:
    import math
    from ...cosim.errors import UserError
    if args.stop_time is not None and not (math.isfinite(args.stop_time) and args.stop_time > 0):
        raise UserError(f"montecarlo scaling --stop-time {args.stop_time:g}: the stop time must be after the start (0 s)")
    if args.runs is not None and args.runs < 2:
        raise UserError(f"montecarlo scaling --runs {args.runs}: at least 2 runs are needed to compare 1 and 2 workers")
    r = scaling(args.runs or 8, args.stop_time, fmu_dir=args.fmu_dir,
                progress=(lambda m: None) if args.quiet else print)
    for k in (1, 2):
        w = r[f"workers_{k}"]
        print(f"{k} worker(s): {w['runs_per_min']:.2f} runs/min ({w['wall_s']:.1f} s for {r['runs']} runs; median run "
              f"{w['median_run_wall_s']:.1f} s)")
    print(f"speed-up {r['speedup_2']:.2f}, parallel efficiency {100 * r['parallel_efficiency_2']:.0f} % "
          f"(target >= 85 %)")
    if args.out:
        Path(args.out).write_text(json.dumps(r, indent=2) + "\n")
    return 0
