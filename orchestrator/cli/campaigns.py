"""aresi montecarlo, aresi bench: the dispersion campaigns and the performance figures."""

from __future__ import annotations

import argparse
import json
import sys

from ..aresi.system.catalogue import NOMINAL_STOP_S
from .common import Help, UserError


def _cmd_bench(args) -> int:
    from ..aresi.bench import main as bench_main
    import math
    if args.repeats < 1:
        raise UserError(f"bench --repeats {args.repeats}: at least 1 repeat is needed")
    if not (math.isfinite(args.stop_time) and args.stop_time > 0):
        raise UserError(f"bench --stop-time {args.stop_time:g}: the stop time must be after the start (0 s)")
    if args.mc_runs != 0 and args.mc_runs < 2:
        raise UserError(f"bench --mc-runs {args.mc_runs}: 0 (skip), or at least 2 runs to compare 1 and 2 workers")
    try:
        return bench_main(args)
    except FileNotFoundError as exc:
        raise UserError(str(exc)) from None


def _units_of(parameters: dict) -> dict:
    """{"instance.variable": unit} of the dispersed inputs of a record, as their roles declare them
    (None where a swapped component's variable is not one of its role's)."""
    from ..aresi.system.catalogue import MODEL_CLASSES
    out = {}
    for inst, vals in (parameters or {}).items():
        cls = MODEL_CLASSES.get(inst)
        for var in vals:
            v = cls.interface.by_name.get(var) if cls is not None else None
            out[f"{inst}.{var}"] = v.unit if v is not None else None
    return out


def _cmd_montecarlo(args) -> int:
    from ..aresi.montecarlo.campaign import CampaignError, CampaignIncomplete, rerun, run_campaign, same_result
    from ..aresi.montecarlo.spec import SpecError
    try:
        if args.target == "scaling":
            from ..aresi.montecarlo.scaling import main as scaling_main
            return scaling_main(args)
        if args.stop_time is not None:
            # a campaign's stop time is part of what it is (its spec's digest): it lives in the spec
            raise UserError(f"montecarlo --stop-time {args.stop_time:g}: only `montecarlo scaling` takes it; a "
                            "campaign flies its spec's stop time (write `stop_time = ...` in the spec)")
        if args.target == "rerun":
            if not args.dir or args.index is None:
                raise UserError("montecarlo rerun: usage `aresi montecarlo rerun DIR --index I`")
            rec, stored = rerun(args.dir, args.index, fmu_dir=args.fmu_dir)
            shown = {k: rec[k] for k in ("index", "status", "error", "parameters", "summary")}
            shown["parameter_units"] = _units_of(rec["parameters"])
            print(json.dumps(shown, indent=2))
            if stored is None:
                print(f"run {args.index} is not in {args.dir}/runs (not run yet)", file=sys.stderr)
            else:
                same = same_result(rec, stored)
                print(f"identical to the stored run {args.index}: {'yes' if same else 'NO'}", file=sys.stderr)
                return 0 if same else 1
            return 0
        if args.dir:
            raise UserError(f"montecarlo: unexpected argument {args.dir!r}")
        if args.runs is None or args.out is None:
            raise UserError("montecarlo: give --runs N and --out DIR")
        from .terminal import campaign_progress
        progress, stop_progress = campaign_progress(args.quiet)
        try:
            stats = run_campaign(args.target, args.runs, args.out, seed=args.seed, workers=args.workers,
                                 scheduler=args.scheduler, fmu_dir=args.fmu_dir, progress=progress,
                                 on_client=None if args.quiet else _say_dashboard)
        finally:
            stop_progress()
    except CampaignIncomplete as exc:
        # not the user's mistake and not ours: the machine lost runs; a distinct status lets a script retry
        print(f"aresi: campaign not finished: {exc}", file=sys.stderr)
        return 3
    except (SpecError, CampaignError, FileNotFoundError, OSError) as exc:
        raise UserError(str(exc)) from None
    except KeyboardInterrupt:
        raise UserError(f"interrupted; the runs finished so far are kept in {args.out}/runs: run the same command "
                        "to resume") from None
    if stats["runs"] and stats["failed"] == stats["runs"]:
        first = (stats.get("failed_runs") or [{}])[0].get("error") or "see runs.csv"
        raise UserError(f"every one of the {stats['runs']} runs failed (the first: {first}); the records are in "
                        f"{args.out}/runs")
    if not args.quiet:
        loc = stats["loss_of_control"]
        print(f"{stats['runs']} runs ({stats['ran_now']} now), {stats['failed']} failed; loss of control "
              f"{loc['count']} ({100 * (loc['rate'] or 0):.1f} %, 95 % CI {100 * loc['ci95'][0]:.1f}-"
              f"{100 * loc['ci95'][1]:.1f} %); wrote {args.out}/runs.csv, statistics.json, histograms.png, "
              "scatter.png")
    return 0


def _say_dashboard(client) -> None:
    link = getattr(client, "dashboard_link", None)
    if link:
        print(f"Dask dashboard: {link}", file=sys.stderr, flush=True)



def add_parsers(sub) -> None:
    be = sub.add_parser("bench", help="measure the performance figures against their targets (takes minutes)")
    be.add_argument("--out", help="write the figures as JSON here")
    be.add_argument("--repeats", type=int, default=3, help="repeats per measure; medians are reported")
    be.add_argument("--stop-time", type=float, default=NOMINAL_STOP_S, help="simulated seconds per run")
    be.add_argument("--fmu-dir", help="folder of the FMUs (default: as for run)")
    be.add_argument("--mc-runs", type=int, default=8, help="Monte Carlo runs per worker count for the throughput "
                    "and the 2-worker efficiency (0: skip that measure)")
    be.add_argument("--quiet", action="store_true", help="print only the table")
    be.set_defaults(func=_cmd_bench, flies_vehicle=True)
    mc = sub.add_parser("montecarlo", help="a dispersion campaign on Dask (or `montecarlo rerun DIR --index I`)",
                        description="Three forms:\n"
                                    "  aresi montecarlo SPEC --runs N --out DIR [--seed S] [--workers W | --scheduler ADDR]\n"
                                    "      run (or resume) a campaign\n"
                                    "  aresi montecarlo rerun DIR --index I\n"
                                    "      run one run of the campaign in DIR again, here, and say if it is identical\n"
                                    "  aresi montecarlo scaling [--runs N] [--stop-time S] [--out FILE]\n"
                                    "      throughput with 1 and 2 local workers",
                        formatter_class=type("_RawHelp", (argparse.RawDescriptionHelpFormatter, Help), {}))
    mc.add_argument("target", help="the dispersion spec: a shipped one by its name (table34: Table 3.4) or a .toml "
                    "file; or `rerun`, or `scaling` (the 1- vs 2-worker benchmark)")
    mc.add_argument("dir", nargs="?", help="with rerun: the campaign folder")
    mc.add_argument("--runs", type=int, help="number of runs")
    mc.add_argument("--out", help="campaign folder (resumes if it holds the same campaign)")
    mc.add_argument("--seed", type=int, default=0, help="run i's dispersions depend only on (seed, i)")
    mc.add_argument("--workers", type=int, help="local Dask workers (default: one per core)")
    mc.add_argument("--scheduler", help="address of an existing Dask scheduler, e.g. tcp://host:8786")
    mc.add_argument("--index", type=int, help="with rerun: the run to repeat")
    mc.add_argument("--fmu-dir", help="folder of the FMUs (default: as for run)")
    mc.add_argument("--stop-time", type=float, help=f"with scaling only: simulated seconds per run (default "
                    f"{NOMINAL_STOP_S:g}); a campaign takes its spec's stop_time")
    mc.add_argument("--quiet", action="store_true", help="print no progress")
    mc.set_defaults(func=_cmd_montecarlo, flies_vehicle=True)
