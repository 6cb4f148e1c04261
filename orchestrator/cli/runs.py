"""aresi scenarios, aresi run: a scenario or any SSP system into an owned output folder."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from .common import (USER_ERRORS, UserError, check_times, message, output_interval, parse_params, parse_sets,
                     print_fmu_log, report_summary)


def _cmd_scenarios(args) -> int:
    from ..aresi import SCENARIO_DIR, shipped
    width = max(len(n) for n in shipped())
    for name, sc in shipped().items():
        extra = []
        if sc.components:
            extra.append("components: " + ", ".join(f"{r}={c}" for r, c in sc.components.items()))
        if sc.events:
            extra.append(f"{len(sc.events)} event(s)")
        print(f"{name:{width}s}  {sc.description}" + (f" [{'; '.join(extra)}]" if extra else ""))
    print(f"(files in {SCENARIO_DIR}; `aresi run FILE.toml` runs your own)")
    return 0


def _settings(sc, args) -> dict:
    from ..aresi.runs.runner import settings_of
    return settings_of(sc, args.stop_time, args.step, args.algorithm, getattr(args, "stop_on_loss_of_control", False))


def _default_out(name: str, swaps: dict, overrides: dict, settings: dict | None = None) -> Path:
    """results/SCENARIO, with each swapped role, a digest of the parameter overrides and any other
    stop time, step or algorithm in the name: a variant of a scenario never writes over the
    scenario's own results."""
    import hashlib

    from ..cosim.outdir import folder_name
    parts = [name, *(f"{role}-{Path(p).stem}" for role, p in sorted(swaps.items()))]
    if overrides:
        parts.append("params-" + hashlib.sha256(json.dumps(overrides, sort_keys=True).encode()).hexdigest()[:8])
    settings = settings or {}
    if "stop_time_s" in settings:
        parts.append(f"stop-{settings['stop_time_s']:g}s")
    if "step_s" in settings:
        parts.append(f"step-{settings['step_s']:g}s")
    if "algorithm" in settings:
        parts.append(settings["algorithm"])
    if settings.get("stop_on_loss_of_control"):
        parts.append("stop-on-loss-of-control")
    return Path("results") / folder_name(parts)


def _variant(swaps: dict, overrides: dict, res, settings: dict | None = None) -> dict:
    from ..aresi.runs.runner import variant_of
    return variant_of(swaps, overrides, res.checksums, settings)


def _cmd_run(args) -> int:
    if args.ssp:
        if args.scenario:
            raise UserError("give a scenario or --ssp FILE, not both")
        return _run_ssp(args)
    if not args.scenario:
        raise UserError("run: give a scenario name (see `aresi scenarios`), a .toml file, or --ssp FILE")
    from ..aresi import get_scenario, run
    from ..aresi.runs.plots import PLOT_NAMES, plot_run
    from ..aresi.runs.results import write_results
    from ..cosim.compare import variant_label
    from ..cosim.formats import parse_formats, write_formats

    try:
        sc = get_scenario(args.scenario)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    overrides = parse_params(args.param)
    swaps = parse_sets(args.set)
    check_times(args)
    settings = _settings(sc, args)
    out = Path(args.out) if args.out else _default_out(sc.name, swaps, overrides, settings)

    formats = parse_formats(args.format)
    interval = output_interval(args)

    def simulate(sink, progress):
        return run(sc, overrides=overrides, stop_time=args.stop_time, step=args.step,
                   algorithm=args.algorithm, backend=args.backend, swaps=swaps,
                   fmu_dir=Path(args.fmu_dir) if args.fmu_dir else None, sink=sink, progress=progress,
                   step_timeout=args.step_timeout, overrides_from="--param", record_patterns=args.record,
                   output_interval=interval, stop_on_loss_of_control=args.stop_on_loss_of_control, fmi=args.fmi)

    def summarize(res, folder, **kw):
        return write_results(res, folder, streamed=True, variant=_variant(swaps, overrides, res, settings), **kw)

    def products(res, folder):
        files = write_formats(res, folder, formats)
        if not args.no_plots and not args.record:  # the standard figures need the standard signals
            label = variant_label(sc.name, _variant(swaps, overrides, res, settings))
            files += plot_run(res, folder, fmt=args.plot_format, label=label)
        return files

    if not args.quiet:
        from .terminal import printable
        print(f"running {printable(sc.name)} ({args.backend}) ...", file=sys.stderr)
    res, summary, files = _run_into(out, args, simulate, summarize, products,
                                    ["results.csv", "results.mat", "results.parquet", "summary.json", "report.html",
                                     *PLOT_NAMES])
    print_fmu_log(res)
    report_summary(args, summary, out, files)
    return 0


def _run_into(out: Path, args, simulate, summarize, products, previous: list):
    """Run into an owned output folder (cosim.outdir): the CSV streamed into its staging folder,
    then the other files (products(res, folder) -> paths: other formats, figures), then the
    summary (with the run id and the digest of every file it wrote), then all of them moved in
    at once. A run that fails keeps what it computed, marked incomplete; one that fails before
    its first point changes nothing on disk. Returns (results, summary, the products' paths)."""
    from ..cosim.outdir import OutputDir, OutputError
    from ..cosim.results import CsvSink, OutputWriteFailed, files_of

    outdir = OutputDir(out, "--out" if args.out else "output folder")
    staging = outdir.open(previous)
    for note in outdir.notes:
        print(f"aresi: note: {note}", file=sys.stderr)
    try:
        try:
            sink = CsvSink(staging / "results.csv")
        except OSError as exc:
            raise OutputError(f"{out}: cannot write results.csv ({exc.strerror})") from None
        from .terminal import progress as make_progress
        progress, stop_progress = make_progress(args.quiet)
        res, error = None, None
        try:
            res = simulate(sink, progress)
        except USER_ERRORS as exc:
            error = exc
        finally:
            stop_progress()
        try:
            sink.close()
        except OutputWriteFailed as exc:
            error = error or exc
        if error is not None:
            partial = getattr(error, "partial_results", None) or res
            msg = message(error)
            if partial is None or not len(partial.time):
                raise UserError(msg) from None  # nothing computed: the folder is left as it was
            t_kept = partial.time[-1]
            if isinstance(error, OutputWriteFailed):  # it names the staged file: name the user's
                msg = f"{out}/{msg}"
                t_kept = sink.t_written  # the CSV holds only the rows written whole
            kept = "no row" if t_kept is None else f"results up to t = {t_kept:g} s"
            _summarize_after(summarize, partial, staging, outdir, out, msg)
            outdir.commit()
            raise UserError(f"{msg} ({kept} kept in {out})") from None
        names, failed = [], None
        try:
            names = [Path(f).name for f in products(res, staging)]
        except BaseException as exc:  # noqa: BLE001 -- whatever stops a product, the results are kept
            failed = exc
        if failed is None:
            try:
                summary = summarize(res, staging, extra=_run_fields(outdir, files_of(staging)))
            except (OSError, KeyboardInterrupt) as exc:
                failed = exc
        if failed is not None:
            # an interrupt, a full disk or a fault of ours while the other files were written: the
            # file being written is dropped, and the summary says which are whole and that the run's
            # output is incomplete
            what = message(failed) if isinstance(failed, KeyboardInterrupt) else \
                f"cannot write ({failed.strerror or failed})" if isinstance(failed, OSError) else \
                f"internal error: {type(failed).__name__}: {failed}"
            msg = f"writing the results' other files stopped: {what}"
            _summarize_after(summarize, res, staging, outdir, out, msg)
            outdir.commit()
            if isinstance(failed, (KeyboardInterrupt, OSError, UserError)):
                raise UserError(f"{msg} (the simulation finished: results.csv and summary.json are in {out}; "
                                "summary.json lists the other files that are whole)") from None
            raise failed
        outdir.commit()
        return res, summary, [out / f for f in names]
    finally:
        outdir.close()


def _summarize_after(summarize, res, staging: Path, outdir, out: Path, msg: str) -> None:
    """The summary of a run whose writing stopped: complete false with the reason, beside the files
    that are whole (a half-written *.part is removed). If even the summary cannot be written (the disk
    is full), the other files this run wrote are given up to make room for it, results.csv kept."""
    from ..cosim.outdir import STAGING_MARKER, OutputError
    from ..cosim.results import files_of
    for part in staging.glob("*.part"):
        part.unlink(missing_ok=True)
    try:
        summarize(res, staging, complete=False, error=msg, extra=_run_fields(outdir, files_of(staging)))
        return
    except (OSError, KeyboardInterrupt):
        pass
    for p in staging.iterdir():
        if p.name not in ("results.csv", STAGING_MARKER):
            p.unlink(missing_ok=True)
    try:
        summarize(res, staging, complete=False, error=f"{msg}; the other files were removed to make room for the "
                  "summary", extra=_run_fields(outdir, files_of(staging)))
    except (OSError, KeyboardInterrupt) as exc:
        for part in staging.glob("*.part"):
            part.unlink(missing_ok=True)
        raise OutputError(f"{out}/summary.json: cannot write ({getattr(exc, 'strerror', None) or exc}); "
                          f"{out}/results.csv holds the run") from None


def _run_fields(outdir, files: dict) -> dict:
    return {"run_id": outdir.run_id, "files": files}


def _run_ssp(args) -> int:
    from ..cosim.formats import parse_formats, write_formats
    from ..cosim.results import write_system_summary
    from ..aresi.system.builds import fmu_file
    from ..cosim.system import System

    if args.param or args.backend != "fmu":
        raise UserError("--param and --backend apply to scenarios; an SSP system has its own parameter bindings "
                        "and runs its FMUs")
    if args.stop_on_loss_of_control:
        raise UserError("--stop-on-loss-of-control applies to the Ares-I scenarios: an SSP system has no loss of "
                        "control defined")
    check_times(args)
    from ..cosim.outdir import folder_name
    out = Path(args.out) if args.out else Path("results") / folder_name([Path(args.ssp).stem])
    try:
        sources = {name: fmu_file(text, f"--set {name}={text}", fmu_dir=args.fmu_dir)
                   for name, text in parse_sets(args.set, "COMPONENT").items()}
        system = System.from_ssp(args.ssp, sources=sources)
    except USER_ERRORS as exc:
        raise UserError(str(exc)) from None

    formats = parse_formats(args.format)
    interval = output_interval(args)

    def simulate(sink, progress):
        record = system.select(args.record, "--record") if args.record else None
        return system.simulate(args.stop_time, step=args.step, algorithm=args.algorithm, sink=sink, progress=progress,
                               step_timeout=args.step_timeout, record=record, output_interval=interval)

    try:
        res, summary, files = _run_into(out, args, simulate, write_system_summary,
                                        lambda res, folder: write_formats(res, folder, formats),
                                        ["results.csv", "results.mat", "results.parquet", "summary.json", "report.html"])
    finally:
        system.close()
    print_fmu_log(res)
    report_summary(args, summary, out, files, table=False)
    return 0



def add_parsers(sub) -> None:
    s = sub.add_parser("scenarios", help="list the scenarios")
    s.set_defaults(func=_cmd_scenarios)
    r = sub.add_parser("run", help="run a scenario")
    r.add_argument("scenario", nargs="?", help="a scenario name (aresi scenarios) or a scenario .toml file")
    r.add_argument("--ssp", metavar="FILE", help="run an SSP system (.ssp or .ssd) instead of a scenario")
    r.add_argument("--set", action="append", metavar="ROLE=FMU",
                   help="put another FMU in one of the scenario's roles: a built FMU by its name (aresi fmus) or an .fmu "
                        "file; checked first. With --ssp: COMPONENT=FMU, the FMU of one of the system's components")
    r.add_argument("--out", help="output folder (default results/SCENARIO)")
    r.add_argument("--backend", default="fmu", choices=["fmu", "inprocess"],
                   help="fmu: the built FMUs through fmpy (default); inprocess: the same wrapper classes directly")
    r.add_argument("--fmu-dir", help="folder of the FMUs, built there if missing (default: fmus/ of a checkout, "
                   "else the user's cache)")
    r.add_argument("--fmi", type=int, default=2, choices=[2, 3],
                   help="fly the built FMI 2.0 FMUs (default) or their FMI 3.0 twins (fmi3/ of the FMU folder)")
    r.add_argument("--param", action="append", metavar="INSTANCE.VAR=VALUE", help="override a parameter")
    r.add_argument("--step", type=float, help="communication step in s (default: the scenario's, 0.01 for the shipped ones)")
    r.add_argument("--stop-time", type=float, help="stop time in s (default: the scenario's, 120 for most shipped ones)")
    r.add_argument("--stop-on-loss-of-control", action="store_true",
                   help="end the run at the loss of control (body axis 30 deg off its command, a body rate "
                        "over 15 deg/s or a bending rotation over 0.5 deg); the results up to it are kept")
    r.add_argument("--algorithm", default="jacobi", choices=["jacobi", "gauss-seidel"],
                   help="the master: all FMUs step from the same inputs (jacobi), or in dependency order, each "
                        "with the outputs of those before it (gauss-seidel)")
    r.add_argument("--step-timeout", type=float, metavar="S",
                   help="end the run if one component's step takes longer than S seconds of wall time (off by default)")
    r.add_argument("--format", default="csv", metavar="FORMATS",
                   help="result files, comma-separated: csv (always written, streamed as the run goes), mat "
                        "(MATLAB v5), parquet")
    r.add_argument("--record", nargs="+", metavar="PATTERN",
                   help="record only the variables matching these globs over INSTANCE.VARIABLE, e.g. 'vehicle.*' "
                        "'controller.delta_?_cmd' (default: the scenario's signals)")
    r.add_argument("--output-interval", type=float, metavar="S",
                   help="record every S seconds, a whole number of steps (default: every step)")
    r.add_argument("--plot-format", default="png", choices=["png", "svg", "pdf"], help="format of the figures")
    r.add_argument("--json", action="store_true", help="print the whole summary as JSON instead of the outcome table")
    r.add_argument("--no-plots", action="store_true", help="write no figures")
    r.add_argument("--quiet", action="store_true", help="print nothing but errors and FMU warnings")
    r.set_defaults(func=_cmd_run, flies_vehicle=True)  # not with --ssp
