"""The `aresi` command line (also `python -m orchestrator`).

  aresi build                          build the FMUs and the Ares-I system (AresI.ssp) into fmus/
  aresi scenarios                      list the scenarios
  aresi run SCENARIO [--out DIR] ...   run one (a name or a .toml file): results.csv, summary.json, plots
  aresi run --ssp FILE [--out DIR]     run any SSP system of FMI 2.0 co-simulation FMUs
  aresi describe FMU                   the FMU's interface table
  aresi analyze impulse|loci|mu|...    the dissertation's analyses (JSON + PNG)
  aresi figures [--out DIR]            every result figure of the dissertation, with figures.json
  aresi validate                       every check against the dissertation
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .cosim.errors import UserError
from .cosim.outdir import make_folder


def _cmd_scenarios(args) -> int:
    from .aresi import SCENARIO_DIR, shipped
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


def _parse_sets(items, what: str = "ROLE") -> dict:
    out: dict = {}
    for item in items or []:
        role, sep, path = item.partition("=")
        if not sep or not role or not path:
            raise UserError(f"--set {item!r}: expected {what}=PATH.fmu")
        if role in out:
            raise UserError(f"--set {item!r}: role {role!r} is set twice")
        out[role] = path
    return out


def _parse_params(items) -> dict:
    out: dict = {}
    for item in items or []:
        key, sep, val = item.partition("=")
        inst, dot, var = key.partition(".")
        if not sep or not dot or not var:
            raise UserError(f"--param {item!r}: expected INSTANCE.VARIABLE=VALUE")
        if val.strip().lower() in ("true", "false"):
            value = val.strip().lower() == "true"  # for Boolean variables; a Real refuses it
        else:
            try:
                value = float(val)
            except ValueError:
                raise UserError(f"--param {item!r}: {val!r} is not a number (or true or false)") from None
            if value.is_integer() and abs(value) < 2 ** 53 and "." not in val and "e" not in val.lower():
                value = int(value)  # 3 stays 3 for an Integer; a Real takes it as 3.0
        out.setdefault(inst, {})[var] = value
    return out


def _settings(sc, args) -> dict:
    """What a run sets differently from its scenario besides swaps and parameters: the stop time, the
    step and the master algorithm, where they differ."""
    out = {}
    if args.stop_time is not None and args.stop_time != sc.stop_time:
        out["stop_time_s"] = args.stop_time
    if args.step is not None and args.step != sc.step:
        out["step_s"] = args.step
    if args.algorithm != "jacobi":
        out["algorithm"] = args.algorithm
    if getattr(args, "stop_on_loss_of_control", False):
        out["stop_on_loss_of_control"] = True
    return out


def _default_out(name: str, swaps: dict, overrides: dict, settings: dict | None = None) -> Path:
    """results/SCENARIO, with each swapped role, a digest of the parameter overrides and any other
    stop time, step or algorithm in the name: a variant of a scenario never writes over the
    scenario's own results."""
    import hashlib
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
    return Path("results") / "+".join(parts)


def _variant(swaps: dict, overrides: dict, res, settings: dict | None = None) -> dict:
    """How a run differs from its scenario, for its summary: swapped FMUs by role, file name and the
    digest the run computed when it loaded them; the overrides; another stop time, step or algorithm."""
    return {"swaps": {role: {"file": Path(p).name, "sha256": res.checksums.get(role)}
                      for role, p in sorted(swaps.items())}, "overrides": overrides, **(settings or {})}


def _user_errors():
    """What a command reports in one line: the user's mistakes, the failures of the FMUs and models
    they run, a build that cannot be done here, an interrupt. Anything else is a fault of ours."""
    from components.common.model import ModelError
    from fmus.build import FmuBuildError
    from fmus.loader import LoaderBuildError
    return (UserError, ModelError, FmuBuildError, LoaderBuildError, KeyboardInterrupt)


def _cmd_run(args) -> int:
    if args.ssp:
        if args.scenario:
            raise UserError("give a scenario or --ssp FILE, not both")
        return _run_ssp(args)
    if not args.scenario:
        raise UserError("run: give a scenario name (see `aresi scenarios`), a .toml file, or --ssp FILE")
    from .aresi import get_scenario, run
    from .aresi.plots import PLOT_NAMES, plot_run
    from .aresi.results import write_results
    from .cosim.compare import variant_label
    from .cosim.formats import parse_formats, write_formats

    try:
        sc = get_scenario(args.scenario)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    overrides = _parse_params(args.param)
    swaps = _parse_sets(args.set)
    _check_times(args)
    settings = _settings(sc, args)
    out = Path(args.out) if args.out else _default_out(sc.name, swaps, overrides, settings)

    formats = parse_formats(args.format)
    interval = _output_interval(args)

    def simulate(sink, progress):
        return run(sc, overrides=overrides, stop_time=args.stop_time, step=args.step,
                   algorithm=args.algorithm, backend=args.backend, swaps=swaps,
                   fmu_dir=Path(args.fmu_dir) if args.fmu_dir else None, sink=sink, progress=progress,
                   step_timeout=args.step_timeout, overrides_from="--param", record_patterns=args.record,
                   output_interval=interval, stop_on_loss_of_control=args.stop_on_loss_of_control)

    def summarize(res, folder, **kw):
        return write_results(res, folder, streamed=True, variant=_variant(swaps, overrides, res, settings), **kw)

    def products(res, folder):
        files = write_formats(res, folder, formats)
        if not args.no_plots and not args.record:  # the standard figures need the standard signals
            label = variant_label(sc.name, _variant(swaps, overrides, res, settings))
            files += plot_run(res, folder, fmt=args.plot_format, label=label)
        return files

    if not args.quiet:
        print(f"running {sc.name} ({args.backend}) ...", file=sys.stderr)
    res, summary, files = _run_into(out, args, simulate, summarize, products,
                                    ["results.csv", "results.mat", "results.parquet", "summary.json", "report.html",
                                     *PLOT_NAMES])
    _print_fmu_log(res)
    _report(args, summary, out, files)
    return 0


def _output_interval(args):
    import math
    v = getattr(args, "output_interval", None)
    if v is not None and not (math.isfinite(v) and v > 0):
        raise UserError(f"--output-interval {v:g}: a positive number of seconds (a whole number of steps)")
    return v


def _report(args, summary: dict, out: Path, files: list, table: bool = True) -> None:
    """The outcome table (or, with --json or for a system that has no outcomes, the summary) on
    stdout; what was written on stderr."""
    if args.quiet:
        return
    if args.json or not table:
        print(json.dumps({k: v for k, v in summary.items() if k not in ("units", "files", "final_values")}, indent=2))
    else:
        from .terminal import outcome_table
        print(outcome_table(summary, out))
    names = ["results.csv", *[Path(f).name for f in files], "summary.json"]
    print(f"wrote {out}/: {', '.join(names)}", file=sys.stderr)


def _run_into(out: Path, args, simulate, summarize, products, previous: list):
    """Run into an owned output folder (cosim.outdir): the CSV streamed into its staging folder,
    then the other files (products(res, folder) -> paths: other formats, figures), then the
    summary (with the run id and the digest of every file it wrote), then all of them moved in
    at once. A run that fails keeps what it computed, marked incomplete; one that fails before
    its first point changes nothing on disk. Returns (results, summary, the products' paths)."""
    from .cosim.outdir import OutputDir, OutputError
    from .cosim.results import CsvSink, OutputWriteFailed, files_of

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
        except _user_errors() as exc:
            error = exc
        finally:
            stop_progress()
        try:
            sink.close()
        except OutputWriteFailed as exc:
            error = error or exc
        if error is not None:
            partial = getattr(error, "partial_results", None) or res
            msg = _message(error)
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
            what = _message(failed) if isinstance(failed, KeyboardInterrupt) else \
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
    from .cosim.outdir import STAGING_MARKER
    from .cosim.results import files_of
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


def _message(exc) -> str:
    if isinstance(exc, KeyboardInterrupt):
        return str(exc) or "interrupted"
    return str(exc)


def _check_times(args) -> None:
    import math
    if args.step is not None and not (math.isfinite(args.step) and args.step > 0):
        raise UserError(f"--step {args.step:g}: the step must be a positive number of seconds")
    if args.stop_time is not None and not (math.isfinite(args.stop_time) and args.stop_time > 0):
        raise UserError(f"--stop-time {args.stop_time:g}: the stop time must be after the start (0 s)")
    timeout = getattr(args, "step_timeout", None)
    if timeout is not None and not (math.isfinite(timeout) and timeout > 0):
        raise UserError(f"--step-timeout {timeout:g}: the timeout must be a positive number of seconds")


def _print_fmu_log(res, limit: int = 10) -> None:
    """Pass the master's warnings (an event that cannot act, a loop broken by a delay) and the FMUs'
    warnings and errors on to the user (all of them are in summary.json)."""
    for w in getattr(res, "warnings", []):
        print(f"aresi: warning: {w}", file=sys.stderr)
    log = getattr(res, "fmu_log", [])
    for e in log[:limit]:
        when = "" if e["time_s"] is None else f" at t = {e['time_s']:g} s"
        print(f"FMU {e['instance']}{when} [{e['status']}] {e['message']}", file=sys.stderr)
    if len(log) > limit:
        print(f"... {len(log) - limit} more FMU messages in summary.json", file=sys.stderr)


def _run_ssp(args) -> int:
    from .cosim.formats import parse_formats, write_formats
    from .cosim.results import write_system_summary
    from .cosim.system import System

    if args.param or args.backend != "fmu":
        raise UserError("--param and --backend apply to scenarios; an SSP system has its own parameter bindings "
                        "and runs its FMUs")
    if args.stop_on_loss_of_control:
        raise UserError("--stop-on-loss-of-control applies to the Ares-I scenarios: an SSP system has no loss of "
                        "control defined")
    _check_times(args)
    out = Path(args.out or f"results/{Path(args.ssp).stem}")
    try:
        system = System.from_ssp(args.ssp, sources=_parse_sets(args.set, "COMPONENT"))
    except _user_errors() as exc:
        raise UserError(str(exc)) from None

    formats = parse_formats(args.format)
    interval = _output_interval(args)

    def simulate(sink, progress):
        record = system.select(args.record, "--record") if args.record else None
        return system.simulate(args.stop_time, args.step, args.algorithm, sink=sink, progress=progress,
                               step_timeout=args.step_timeout, record=record, output_interval=interval)

    try:
        res, summary, files = _run_into(out, args, simulate, write_system_summary,
                                        lambda res, folder: write_formats(res, folder, formats),
                                        ["results.csv", "results.mat", "results.parquet", "summary.json", "report.html"])
    finally:
        system.close()
    _print_fmu_log(res)
    _report(args, summary, out, files, table=False)
    return 0


def _cmd_bench(args) -> int:
    from .aresi.bench import main as bench_main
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


def _cmd_montecarlo(args) -> int:
    from .aresi.montecarlo.campaign import CampaignError, rerun, run_campaign, same_result
    from .aresi.montecarlo.spec import SpecError
    try:
        if args.target == "scaling":
            from .aresi.montecarlo.scaling import main as scaling_main
            return scaling_main(args)
        if args.target == "rerun":
            if not args.dir or args.index is None:
                raise UserError("montecarlo rerun: usage `aresi montecarlo rerun DIR --index I`")
            rec, stored = rerun(args.dir, args.index, fmu_dir=args.fmu_dir)
            print(json.dumps({k: rec[k] for k in ("index", "status", "error", "parameters", "summary")}, indent=2))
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


def _cmd_validate(args) -> int:
    from .aresi.validation import validate
    out = make_folder(args.out or "results/validation")
    checks = validate(out, progress=(lambda m: None) if args.quiet else (lambda m: print(m, file=sys.stderr)))
    from .aresi.validation import KIND_ORDER, counts_by_kind, ordered
    n = {s: sum(c["status"] == s for c in checks) for s in ("pass", "fail", "reported", "not_implemented")}
    by_kind = counts_by_kind(checks)
    if not args.quiet:
        for kind in KIND_ORDER:
            print(f"{kind}: " + ", ".join(f"{k} {st.replace('_', ' ')}" for st, k in by_kind[kind].items() if k))
            for c in ordered(checks):
                if c.get("kind") == kind:
                    print(f"  {c['status']:16s} {c['id']}")
    print(f"{n['pass']} pass, {n['fail']} fail, {n['reported']} reported, {n['not_implemented']} not implemented; "
          f"wrote {out}/validation.json and validation.md")
    return 1 if n["fail"] else 0


def _cmd_figures(args) -> int:
    from .aresi.figures import write_figures
    from .aresi.figures import select
    only = [x for item in args.only or [] for x in item.split(",") if x]
    select(only or None)  # a wrong id is refused before any folder is made
    out = make_folder(args.out or "results/figures")
    say = (lambda m: None) if args.quiet else (lambda m: print(m, file=sys.stderr, flush=True))
    entries = write_figures(out, only or None, say)
    made = [e for e in entries if e.get("made")]
    print(f"{len(made)} of {len(entries)} figures of the dissertation in {out} ({sum('why' in e for e in entries)} "
          f"cannot be made: diagrams, photographs, a profile the text does not hold); figures.json lists them all")
    return 0


def _cmd_plot(args) -> int:
    import os
    from .cosim.compare import plot_signals
    if args.show and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or sys.platform in ("win32",
                                                                                                         "darwin")):
        raise UserError("plot --show: no display here (DISPLAY is not set); the figure is written with --out")
    path = plot_signals(args.dir, args.var, args.out, radians=args.radians, show=args.show)
    if not args.quiet:
        print(f"wrote {path}", file=sys.stderr)
    return 0


def _cmd_compare(args) -> int:
    from .cosim.compare import compare, summary_line
    out = Path(args.out or "results/comparison")
    report = compare(args.dirs, out, signals=args.signals)
    if not args.quiet:
        for line in summary_line(report):
            print(line)
        print(f"wrote {out}/comparison.json" + (f" and {len(report['figures'])} figure(s)" if report["figures"] else ""),
              file=sys.stderr)
    return 0


def _cmd_report(args) -> int:
    from .aresi.report import write_report
    path = write_report(Path(args.dir))
    if not args.quiet:
        print(f"wrote {path}", file=sys.stderr)
    return 0


def _cmd_describe(args) -> int:
    from .cosim.backends.fmu import describe
    try:
        print(describe(args.fmu))
    except (ValueError, FileNotFoundError) as exc:
        raise UserError(str(exc)) from None
    return 0


def _cmd_build(args) -> int:
    from fmus.build import ROOT, build_all, default_fmu_dir, write_interface_docs
    from .aresi import export_ssp, fmu_specs
    from .aresi.system_fmu import build_system_fmu
    out = Path(args.out) if args.out else default_fmu_dir()
    build_all(out, fmu_specs(), quiet=args.quiet)
    ssp = export_ssp(out / "AresI.ssp", fmu_dir=out)
    if not args.quiet:
        print(f"wrote {ssp} (the nominal Ares-I system: the five role FMUs, wiring and parameters)")
    system = build_system_fmu(out)
    if not args.quiet:
        print(f"built {system} (the nominal Ares-I system as one FMU, for tools that take a single FMU)")
    if (ROOT / "docs").is_dir():
        write_interface_docs(ROOT / "docs" / "fmus", fmu_specs())
    return 0


def _cmd_analyze(args) -> int:
    out = make_folder(args.out or f"results/analysis-{args.analysis}")
    if args.analysis == "impulse":
        from analysis.plots import plot_impulse_responses
        paths = plot_impulse_responses(out)
    elif args.analysis == "loci":
        from analysis.loci import analyze
        from .aresi.linear import operating_point
        paths = analyze(out, operating_point(60.0, "rigid"))
    elif args.analysis == "linearize":
        from analysis.linearize import analyze
        from .aresi.linear import operating_point
        paths = analyze(out, operating_point(60.0, "rigid"))
    elif args.analysis == "rolldrift":
        from analysis.rolldrift import analyze
        paths = analyze(out)
    elif args.analysis == "hoelkner":
        from analysis.hoelkner import analyze
        paths = analyze(out)
    elif args.analysis == "mu":
        from analysis.robust import analyze
        paths = analyze(out, progress=lambda m: print(m, file=sys.stderr))
    elif args.analysis == "axisym":
        from .aresi.axisym_analysis import analyze
        paths = analyze(out, progress=lambda m: print(m, file=sys.stderr))
    else:  # argparse restricts the choices
        raise UserError(f"unknown analysis {args.analysis!r}")
    for p in paths:
        print(p)
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse prints the whole usage before its error; one line that names the option and points
    to --help is what the rest of the tool gives."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


class _Help(argparse.HelpFormatter):
    """Help that shows each option's default, where it has one worth showing."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "%(default)" not in text and "(default" not in text and action.default not in (None, False,
                                                                                          argparse.SUPPRESS):
            text += " (default: %(default)s)"
        return text


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version("aresi-cosim")
    except PackageNotFoundError:
        return "(not installed)"


def build_parser() -> argparse.ArgumentParser:
    from .aresi.catalogue import NOMINAL_STOP_S
    p = _Parser(prog="aresi", description="Ares-I ascent co-simulation component set", formatter_class=_Help)
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    p.add_argument("--version", action="version", version=f"aresi-cosim {_version()}")
    # --debug is also taken after the command; SUPPRESS keeps a --debug before it from being reset
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add = sub.add_parser

    def add_parser(name, **kw):
        kw.setdefault("formatter_class", _Help)
        return _add(name, parents=[common], **kw)
    sub.add_parser = add_parser
    b = sub.add_parser("build", help="build the FMUs (same as python build_fmus.py)")
    b.add_argument("--out", help="output folder (default: fmus/ of a checkout, else the user's cache)")
    b.add_argument("--quiet", action="store_true", help="print nothing but errors")
    b.set_defaults(func=_cmd_build)
    s = sub.add_parser("scenarios", help="list the scenarios")
    s.set_defaults(func=_cmd_scenarios)
    r = sub.add_parser("run", help="run a scenario")
    r.add_argument("scenario", nargs="?", help="a scenario name (aresi scenarios) or a scenario .toml file")
    r.add_argument("--ssp", metavar="FILE", help="run an SSP system (.ssp or .ssd) instead of a scenario")
    r.add_argument("--set", action="append", metavar="ROLE=FMU",
                   help="put another FMU in a role (vehicle, guidance, controller, rcs, flex); checked first. With --ssp: "
                        "COMPONENT=FMU, the FMU of a component (also one whose source lies outside the archive)")
    r.add_argument("--out", help="output folder (default results/SCENARIO)")
    r.add_argument("--backend", default="fmu", choices=["fmu", "inprocess"],
                   help="fmu: the built FMUs through fmpy (default); inprocess: the same wrapper classes directly")
    r.add_argument("--fmu-dir", help="folder of the FMUs, built there if missing (default: fmus/ of a checkout, "
                   "else the user's cache)")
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
    r.set_defaults(func=_cmd_run)
    be = sub.add_parser("bench", help="measure the performance figures against their targets (takes minutes)")
    be.add_argument("--out", help="write the figures as JSON here")
    be.add_argument("--repeats", type=int, default=3, help="repeats per measure; medians are reported")
    be.add_argument("--stop-time", type=float, default=NOMINAL_STOP_S, help="simulated seconds per run")
    be.add_argument("--fmu-dir", help="folder of the FMUs (default: as for run)")
    be.add_argument("--mc-runs", type=int, default=8, help="Monte Carlo runs per worker count for the throughput "
                    "and the 2-worker efficiency (0: skip that measure)")
    be.add_argument("--quiet", action="store_true", help="print only the table")
    be.set_defaults(func=_cmd_bench)
    mc = sub.add_parser("montecarlo", help="a dispersion campaign on Dask (or `montecarlo rerun DIR --index I`)",
                        description="Three forms:\n"
                                    "  aresi montecarlo SPEC.toml --runs N --out DIR [--seed S] [--workers W | --scheduler ADDR]\n"
                                    "      run (or resume) a campaign\n"
                                    "  aresi montecarlo rerun DIR --index I\n"
                                    "      run one run of the campaign in DIR again, here, and say if it is identical\n"
                                    "  aresi montecarlo scaling [--runs N] [--stop-time S] [--out FILE]\n"
                                    "      throughput with 1 and 2 local workers",
                        formatter_class=type("_RawHelp", (argparse.RawDescriptionHelpFormatter, _Help), {}))
    mc.add_argument("target", help="the dispersion spec (.toml; orchestrator/aresi/montecarlo/specs/table34.toml is "
                    "Table 3.4), or `rerun`, or `scaling` (the 1- vs 2-worker benchmark)")
    mc.add_argument("dir", nargs="?", help="with rerun: the campaign folder")
    mc.add_argument("--runs", type=int, help="number of runs")
    mc.add_argument("--out", help="campaign folder (resumes if it holds the same campaign)")
    mc.add_argument("--seed", type=int, default=0, help="run i's dispersions depend only on (seed, i)")
    mc.add_argument("--workers", type=int, help="local Dask workers (default: one per core)")
    mc.add_argument("--scheduler", help="address of an existing Dask scheduler, e.g. tcp://host:8786")
    mc.add_argument("--index", type=int, help="with rerun: the run to repeat")
    mc.add_argument("--fmu-dir", help="folder of the FMUs (default: as for run)")
    mc.add_argument("--stop-time", type=float, help=f"with scaling: simulated seconds per run (default {NOMINAL_STOP_S:g})")
    mc.add_argument("--quiet", action="store_true", help="print no progress")
    mc.set_defaults(func=_cmd_montecarlo)
    v = sub.add_parser("validate", help="every check against the dissertation: validation.json and .md")
    v.add_argument("--out", help="output folder (default results/validation)")
    v.add_argument("--quiet", action="store_true", help="print no progress")
    v.set_defaults(func=_cmd_validate)
    fg = sub.add_parser("figures", help="every result figure of the dissertation the model can make, with figures.json")
    fg.add_argument("--out", help="output folder (default results/figures)")
    fg.add_argument("--only", nargs="+", metavar="ID", help="figure ids (2.12, B.7) or chapters (2, 3, 4, 5, B), "
                    "space- or comma-separated; default: all (several minutes: it flies the ascents it draws)")
    fg.add_argument("--quiet", action="store_true", help="print no progress")
    fg.set_defaults(func=_cmd_figures)
    pl = sub.add_parser("plot", help="plot chosen signals of a results folder against time")
    pl.add_argument("dir", help="a results folder (written by aresi run)")
    pl.add_argument("var", nargs="+", metavar="VAR", help="signals, INSTANCE.VARIABLE, globs allowed ('vehicle.q?')")
    pl.add_argument("--out", help="the figure file; its suffix (.png, .svg, .pdf) sets the format (default "
                                  "DIR/plot_<first signal>.png)")
    pl.add_argument("--radians", action="store_true", help="draw angles as recorded, in radians, not unwrapped")
    pl.add_argument("--show", action="store_true", help="also open the figure in a window (needs a display)")
    pl.add_argument("--quiet", action="store_true", help="print nothing but errors")
    pl.set_defaults(func=_cmd_plot)
    cm = sub.add_parser("compare", help="compare results folders: comparison.json and overlays of the largest differences")
    cm.add_argument("dirs", nargs="+", metavar="DIR", help="two or more results folders; the first is the reference")
    cm.add_argument("--out", help="output folder (default results/comparison)")
    cm.add_argument("--signals", nargs="+", metavar="PATTERN", help="compare only these signals (globs, "
                                                                    "'vehicle.*'); the outcomes are always compared")
    cm.add_argument("--quiet", action="store_true", help="print nothing but errors")
    cm.set_defaults(func=_cmd_compare)
    rp = sub.add_parser("report", help="a self-contained report.html of a run, Monte Carlo or validation folder")
    rp.add_argument("dir", help="the folder (of aresi run, aresi montecarlo or aresi validate)")
    rp.add_argument("--quiet", action="store_true", help="print nothing but errors")
    rp.set_defaults(func=_cmd_report)
    d = sub.add_parser("describe", help="show an FMU's interface: variables, causality, units, start values")
    d.add_argument("fmu", help="the .fmu file")
    d.set_defaults(func=_cmd_describe)
    a = sub.add_parser("analyze", help="linear analyses of the dissertation (JSON + PNG)")
    a.add_argument("analysis", choices=["impulse", "loci", "linearize", "hoelkner", "rolldrift", "mu", "axisym"],
                   help="impulse: Figures 3.11-3.12; loci: root loci 3.4, 3.9, 3.10, Bode plots and margins (JSON); "
                        "linearize: Appendix C at 60 s, analytic and numerical; hoelkner: drift- and load-minimum "
                        "gains and LQR (3.16-3.34); rolldrift: the criterion 4.10-4.13 (Figure 4.5), 4.34 and Table 5.2; mu: robust stability bounds (Figure 3.21) and the weights; "
                        "axisym: Tables 4.4 and 5.3 flown on the axisymmetric body (Figures 4.9-4.25, 5.1-5.24)")
    a.add_argument("--out", help="output folder (default results/analysis-ANALYSIS)")
    a.set_defaults(func=_cmd_analyze)
    return p


def main(argv=None) -> int:
    from .cosim import interrupts
    parser = build_parser()
    args = parser.parse_args(argv)
    old = interrupts.install()
    try:
        _check_environment()
        return args.func(args)
    except UserError as exc:
        if args.debug:
            raise
        print(f"aresi: error: {exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # a fault of ours, not the user's: say so, and keep the traceback
        if args.debug:
            raise
        where = _keep_traceback()
        print(f"aresi: internal error: {type(exc).__name__}: {' '.join(str(exc).split())[:300]} -- a bug in "
              f"aresi-cosim; the traceback is in {where} (--debug prints it here)", file=sys.stderr)
        return 1
    finally:
        interrupts.restore(old)


def _check_environment() -> None:
    """A bad ARESI_VEHICLE_STEP is named before anything runs (an FMU would meet it only at its
    initialization, and say so through its log)."""
    from components.vehicle import compiled_step
    try:
        compiled_step.status()
    except compiled_step.CompiledStepError as exc:
        raise UserError(str(exc)) from None


def _keep_traceback() -> str:
    """The traceback of the exception being handled, in a file of the user's cache folder."""
    import os
    import time
    import traceback

    import platformdirs

    folder = Path(platformdirs.user_cache_dir("aresi-cosim")) / "logs"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"aresi-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.log"
        path.write_text(traceback.format_exc())
        return str(path)
    except OSError:
        return "(not written: the cache folder is not writable)"


if __name__ == "__main__":
    sys.exit(main())
