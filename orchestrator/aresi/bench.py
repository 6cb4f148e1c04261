"""`aresi bench`: the performance figures, measured in one run on this machine.

  1. the nominal scenario through the five FMUs, 120 s at 0.01 s: wall time, real-time factor
  2. the same through the in-process backend
  3. the floor: five trivial FMUs with the roles' interfaces (the same signals), same master
  4. the exported AresI.ssp stepped by libcosim (in its own process)
  5. per step: time inside each FMU's doStep, inside get/set, and in the master itself
  6. peak memory (max RSS) of a nominal run through the FMUs, in a fresh process
  7. the FMU run recording every 0.1 s (--output-interval 0.1) instead of every step
  8. Monte Carlo throughput with 1 and 2 local Dask workers, and the parallel efficiency at 2
  9. the cost of one FMI call (fmi2GetReal, fmi2SetReal, fmi2DoStep) into a trivial FMU, in
     microseconds, through the C function the master calls and through fmpy's method around it,
     on the loader's fast path and with every call through pythonfmu
 10. the nominal in a C host with no Python master: the system FMU (AresISystem.fmu) stepped by a
     small C program (bench_host.c), as a C/C++ tool would run it
(1), (3) and (9) are measured on both of the loader's paths (ARESI_LOADER_FAST_PATH=1 and 0).
Medians over --repeats. Writes JSON (--out) and prints a table.
"""

from __future__ import annotations

import json
import os
import resource
import statistics
import subprocess
import sys
import time
import zipfile
from contextlib import contextmanager
from pathlib import Path

from ..cosim.archive import PrivateDir
from .system.catalogue import NOMINAL_STEP_S, NOMINAL_STOP_S

PATHS = {"fast": "1", "pythonfmu": "0"}  # the loader's paths, by the value of its switch


@contextmanager
def loader_path(value: str):
    """FMUs instantiated inside take the loader's path `value` (ARESI_LOADER_FAST_PATH)."""
    from aresi_cosim.fmus.loader import FAST_PATH_ENV

    old = os.environ.get(FAST_PATH_ENV)
    os.environ[FAST_PATH_ENV] = value
    try:
        yield
    finally:
        if old is None:
            os.environ.pop(FAST_PATH_ENV, None)
        else:
            os.environ[FAST_PATH_ENV] = old


def _timed(fn, acc: list):
    def wrapper(*a, **k):
        t0 = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            acc[0] += time.perf_counter() - t0
    for attr in ("restype", "argtypes", "argnames"):  # what fmpy reads of its ctypes functions
        if hasattr(fn, attr):
            setattr(wrapper, attr, getattr(fn, attr))
    return wrapper


def _run_fmu(fmu_dir, stop, swaps=None, breakdown=False, output_interval=None, fmi=2):
    """One nominal run through fmpy; with breakdown, the time spent inside the FMI calls; fmi=3: the
    FMI 3.0 twins of the FMUs."""
    from .runs import runner as aresi
    from ..cosim.backends import fmu as fmu_backend

    acc: dict = {}
    if breakdown:
        orig_init = fmu_backend.FmuSlave.__init__

        def init(self, *a, **k):
            orig_init(self, *a, **k)
            step, io = [0.0], [0.0]
            acc[self.name] = (step, io)
            # the C entry points, which both fmpy's methods and our prepared readers call: fmpy's
            # table of its ctypes functions where it keeps one, else its methods
            table = getattr(self.fmu, "_functions", None)
            for m, acc_of in (("fmi2DoStep", step), ("fmi2GetReal", io), ("fmi2SetReal", io), ("fmi2GetInteger", io),
                              ("fmi2SetInteger", io)):
                if isinstance(table, dict) and m in table:
                    table[m] = _timed(table[m], acc_of)
                else:
                    setattr(self.fmu, m, _timed(getattr(self.fmu, m), acc_of))
        fmu_backend.FmuSlave.__init__ = init
    try:
        t0 = time.perf_counter()
        aresi.run("nominal", stop_time=stop, backend="fmu", fmu_dir=fmu_dir, swaps=swaps,
                  output_interval=output_interval, fmi=fmi)
        wall = time.perf_counter() - t0
    finally:
        if breakdown:
            fmu_backend.FmuSlave.__init__ = orig_init
    return wall, acc


def _child_peak_rss(fmu_dir, stop) -> float:
    code = (f"import resource; from aresi_cosim.orchestrator.aresi import run; "
            f"run('nominal', stop_time={stop}, backend='fmu', fmu_dir={str(fmu_dir)!r}); "
            f"print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    if out.returncode != 0 or not out.stdout.strip():
        raise RuntimeError(f"bench: the memory run failed (exit {out.returncode}): {out.stderr.strip()[-800:]}")
    return int(out.stdout.strip().splitlines()[-1]) / 1024.0  # ru_maxrss is in KiB on Linux


def per_call_us(fmu: Path, calls: int = 20000, batches: int = 5) -> dict:
    """Microseconds per FMI call into one FMU, the median of `batches` batches of `calls`: the master's
    hot calls through the C function (as FmuSlave calls them), and fmi2GetReal through fmpy's method."""
    from ..cosim.backends.fmu import FmuSlave
    from fmpy.fmi2 import fmi2Real, fmi2True, fmi2ValueReference

    slave = FmuSlave(fmu, "bench")
    try:
        slave.enter_initialization(0.0)
        slave.exit_initialization()
        comp = slave.fmu.component
        out_vr = [slave.vr[n] for n in slave.outputs]
        in_vr = [slave.vr[n] for n in slave.inputs if slave.types[n] == "Real"]
        ovr, obuf = (fmi2ValueReference * len(out_vr))(*out_vr), (fmi2Real * len(out_vr))()
        ivr, ibuf = (fmi2ValueReference * len(in_vr))(*in_vr), (fmi2Real * len(in_vr))()
        get_c, set_c, step_c = (slave.c_function(n) for n in ("fmi2GetReal", "fmi2SetReal", "fmi2DoStep"))
        get_m = slave.fmu.fmi2GetReal
        t = [0.0]

        def do_step(_):
            step_c(comp, t[0], 1e-3, fmi2True)
            t[0] += 1e-3
        measures = {
            "fmi2GetReal": lambda _: get_c(comp, ovr, len(out_vr), obuf),
            "fmi2SetReal": lambda _: set_c(comp, ivr, len(in_vr), ibuf),
            "fmi2DoStep": do_step,
            "fmi2GetReal_through_fmpy_method": lambda _: get_m(comp, ovr, len(out_vr), obuf),
        }
        samples: dict = {name: [] for name in measures}
        for _ in range(batches):  # the measures take turns, so that a slower spell of the machine hits all
            for name, call in measures.items():
                t0 = time.perf_counter()
                for k in range(calls):
                    call(k)
                samples[name].append((time.perf_counter() - t0) / calls * 1e6)
        return {name: statistics.median(v) for name, v in samples.items()}
    finally:
        slave.close()


def compile_c_host(out: Path) -> Path:
    """bench_host.c, compiled with the compiler the FMU loader is built with."""
    from aresi_cosim.fmus.loader import LoaderBuildError, find_compiler, fmi_headers

    compiler = find_compiler()
    exe = Path(out) / "bench_host"
    cmd = [*compiler.command, *compiler.flags, "-O2", "-std=gnu11", "-I", str(fmi_headers()),
           str(Path(__file__).with_name("bench_host.c")), "-o", str(exe), "-ldl"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        first = (done.stderr.strip().splitlines() or ["(no output)"])[0]
        raise LoaderBuildError(f"bench: compiling the C host with {compiler.name} failed: {first}")
    return exe


def c_host_run(exe: Path, system_fmu: Path, stop: float, work: Path) -> dict:
    """The nominal through the system FMU in the C host: {"steps", "loop_s", "total_s", "last"}."""
    from fmpy import extract, read_model_description

    folder = Path(extract(str(system_fmu), unzipdir=str(Path(work) / "system")))
    md = read_model_description(str(folder))
    vrs = [str(v.valueReference) for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    steps = int(round(stop / NOMINAL_STEP_S))
    done = subprocess.run([str(exe), str(folder), md.coSimulation.modelIdentifier, md.guid, str(steps),
                           repr(NOMINAL_STEP_S), *vrs], capture_output=True, text=True)
    if done.returncode != 0 or not done.stdout.strip():
        raise RuntimeError(f"bench: the C host's run failed (exit {done.returncode}): {done.stderr.strip()[-800:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def build_floor(out: Path) -> dict:
    from aresi_cosim.fmus.floor import FLOOR

    from aresi_cosim.fmus.build import FmuSpec, build
    return {role: Path(build(FmuSpec(f"aresi_cosim.fmus.floor:{cls.__name__}"), out)["path"]) for role, cls in FLOOR.items()}


OUTPUT_INTERVAL_S = 0.1


def vehicle_step(fmu_dir: Path) -> dict:
    """What the vehicle steps in, C ("compiled") or Python: in-process (and why), and in the vehicle
    FMU, which carries the compiled step if it was built where that was built and, loaded into this
    process, obeys the same ARESI_VEHICLE_STEP."""
    from aresi_cosim.components.vehicle import compiled_step

    kind, why = compiled_step.status()
    try:
        with zipfile.ZipFile(Path(fmu_dir) / "AresiVehicle.fmu") as z:
            carried = any("/_compiled_step" in n and n.endswith(".so") for n in z.namelist())
    except (OSError, zipfile.BadZipFile):
        carried = False
    forced_python = compiled_step.choice() == "python"
    return {"in_process": kind, "why": why, "fmu": "compiled" if carried and not forced_python else "python",
            "fmu_carries_compiled_step": carried}


def bench(fmu_dir: Path, repeats: int = 3, stop: float = NOMINAL_STOP_S, progress=print, mc_runs: int = 8) -> dict:
    """mc_runs: runs of the Monte Carlo throughput measurement per worker count (0: not measured)."""
    from .runs import runner as aresi
    from .runs.runner import export_ssp

    fmu_dir = Path(fmu_dir)
    steps = int(round(stop / NOMINAL_STEP_S))
    out: dict = {"stop_time_s": stop, "step_s": NOMINAL_STEP_S, "steps": steps, "repeats": repeats,
                 "python": sys.version.split()[0], "vehicle_step": vehicle_step(fmu_dir)}
    with PrivateDir("bench") as tmp:
        floor = build_floor(Path(tmp))
        ssp = fmu_dir / "AresI.ssp"
        if not ssp.is_file():
            export_ssp(ssp, fmu_dir=fmu_dir)
        fmu_w, inproc_w, floor_w, cosim_w, floor_master, fmu_master, sparse_w = [], [], [], [], [], [], []
        fmu_py_w, floor_py_w, host_w, host_total_w, fmu3_w = [], [], [], [], []
        system_fmu = fmu_dir / "AresISystem.fmu"
        if not system_fmu.is_file():  # an installed package's cache holds the role FMUs only
            from .exports.system_fmu import build_system_fmu
            progress("building the system FMU for the C host ...")
            build_system_fmu(fmu_dir)
        host = compile_c_host(Path(tmp))
        breakdown = None
        for k in range(repeats):
            progress(f"repeat {k + 1}/{repeats}: FMUs ...")
            w, _ = _run_fmu(fmu_dir, stop)
            fmu_w.append(w)
            progress(f"repeat {k + 1}/{repeats}: the FMI 3.0 FMUs ...")
            w, _ = _run_fmu(fmu_dir, stop, fmi=3)
            fmu3_w.append(w)
            progress(f"repeat {k + 1}/{repeats}: FMUs, every call through pythonfmu ...")
            with loader_path(PATHS["pythonfmu"]):
                w, _ = _run_fmu(fmu_dir, stop)
            fmu_py_w.append(w)
            progress(f"repeat {k + 1}/{repeats}: FMUs, recording every {OUTPUT_INTERVAL_S:g} s ...")
            # an interval longer than the run records its two ends only
            w, _ = _run_fmu(fmu_dir, stop, output_interval=OUTPUT_INTERVAL_S if stop >= OUTPUT_INTERVAL_S else None)
            sparse_w.append(w)
            progress(f"repeat {k + 1}/{repeats}: in-process ...")
            t0 = time.perf_counter()
            aresi.run("nominal", stop_time=stop, backend="inprocess", reuse=False)  # timed: always flown
            inproc_w.append(time.perf_counter() - t0)
            progress(f"repeat {k + 1}/{repeats}: floor ...")
            w, acc = _run_fmu(fmu_dir, stop, swaps=floor, breakdown=True)
            floor_w.append(w)
            floor_master.append(w - sum(s[0] + io[0] for s, io in acc.values()))
            progress(f"repeat {k + 1}/{repeats}: floor, every call through pythonfmu ...")
            with loader_path(PATHS["pythonfmu"]):
                w, _ = _run_fmu(fmu_dir, stop, swaps=floor)
            floor_py_w.append(w)
            progress(f"repeat {k + 1}/{repeats}: the system FMU in a C host ...")
            r = c_host_run(host, system_fmu, stop, Path(tmp) / f"host{k}")
            host_w.append(r["loop_s"])
            host_total_w.append(r["total_s"])
            out["c_host_steps"] = r["steps"]
            progress(f"repeat {k + 1}/{repeats}: libcosim ...")
            r = subprocess.run([sys.executable, "-m", "aresi_cosim.orchestrator.cosim.libcosim_run", str(ssp), "--stop-time", str(stop),
                                "--get", "vehicle.altitude"], capture_output=True, text=True)
            if r.returncode == 0:
                cosim_w.append(json.loads(r.stdout.strip().splitlines()[-1])["wall_time_s"])
            else:
                out["libcosim_error"] = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "failed"
            progress(f"repeat {k + 1}/{repeats}: FMUs with the per-call breakdown ...")
            w, acc = _run_fmu(fmu_dir, stop, breakdown=True)
            fmu_master.append(w - sum(s[0] + io[0] for s, io in acc.values()))
            if breakdown is None or w < breakdown[0]:
                breakdown = (w, acc)
        progress("peak memory of a run in a fresh process ...")
        rss = _child_peak_rss(fmu_dir, stop)
        progress("the cost of one FMI call into a trivial FMU, on each of the loader's paths ...")
        calls = {}
        for name, value in PATHS.items():
            with loader_path(value):
                calls[name] = per_call_us(floor["rcs"])
    mc = None
    if mc_runs:
        from .montecarlo.scaling import scaling
        progress(f"Monte Carlo: {mc_runs} runs on 1 and on 2 workers ...")
        mc = scaling(mc_runs, stop, fmu_dir=fmu_dir, progress=progress)
    med = statistics.median
    us = 1e6 / steps
    out.update({
        "fmu_wall_s": med(fmu_w), "fmu_real_time_factor": stop / med(fmu_w),
        "fmu3_wall_s": med(fmu3_w), "ratio_fmu3_to_fmu": med(fmu3_w) / med(fmu_w),
        "inprocess_wall_s": med(inproc_w), "floor_wall_s": med(floor_w),
        "fmu_wall_s_pythonfmu": med(fmu_py_w), "floor_wall_s_pythonfmu": med(floor_py_w),
        "ratio_fmu_to_inprocess_pythonfmu": med(fmu_py_w) / med(inproc_w),
        "c_host_system_fmu_loop_s": med(host_w), "c_host_system_fmu_total_s": med(host_total_w),
        "libcosim_wall_s": med(cosim_w) if cosim_w else None,
        "ratio_fmu_to_inprocess": med(fmu_w) / med(inproc_w),
        "ratio_fmu_to_floor": med(fmu_w) / med(floor_w),
        "fmu_output_interval_s": OUTPUT_INTERVAL_S, "fmu_sparse_output_wall_s": med(sparse_w),
        "ratio_libcosim_to_fmu": (med(cosim_w) / med(fmu_w)) if cosim_w else None,
        "master_us_per_step_aresi": med(fmu_master) * us, "master_us_per_step_floor": med(floor_master) * us,
        "ratio_master_aresi_to_floor": med(fmu_master) / med(floor_master),
        "per_step_us": {n: {"do_step": s[0] * us, "get_set": io[0] * us} for n, (s, io) in breakdown[1].items()},
        "breakdown_run_wall_s": breakdown[0],
        "peak_rss_mb": rss,
        "per_call_us_floor_rcs": calls["fast"], "per_call_us_floor_rcs_pythonfmu": calls["pythonfmu"],
        "samples": {"fmu_wall_s": fmu_w, "inprocess_wall_s": inproc_w, "floor_wall_s": floor_w,
                    "libcosim_wall_s": cosim_w, "fmu_sparse_output_wall_s": sparse_w,
                    "fmu_wall_s_pythonfmu": fmu_py_w, "floor_wall_s_pythonfmu": floor_py_w,
                    "c_host_system_fmu_loop_s": host_w, "fmu3_wall_s": fmu3_w},
    })
    if mc is not None:
        out.update({"montecarlo": mc, "mc_runs_per_min_per_worker": mc["workers_1"]["runs_per_min"],
                    "mc_parallel_efficiency_2": mc["parallel_efficiency_2"]})
    return out


TARGETS = [  # (key, comparison, bound, what the issue asks)
    ("fmu_wall_s", "<=", 3.0, "(1) nominal through the FMUs at most 3 s"),
    ("ratio_fmu_to_floor", "<=", 2.0, "(1)/(3) within 2 x the floor of trivial FMUs"),
    ("ratio_fmu_to_inprocess", "<=", 1.6, "(1)/(2) at most 1.6"),
    ("ratio_fmu_to_inprocess", "<=", 1.25, "(1)/(2) at most 1.25 (the moonshot)"),
    ("ratio_libcosim_to_fmu", ">=", 1.5, "(1) at least 1.5 times faster than libcosim (4)"),
    ("ratio_master_aresi_to_floor", "<=", 1.25, "master time per step within 1.25 x the floor's"),
    ("ratio_fmu3_to_fmu", "<=", 1.05, "the nominal through the FMI 3.0 FMUs no slower than through the FMI 2.0 "
                                       "ones (within 5 %, the spread of one run)"),
    ("peak_rss_mb", "<", 400.0, "peak memory under 400 MB"),
    ("mc_parallel_efficiency_2", ">=", 0.85, "(8) Monte Carlo parallel efficiency on 2 workers at least 85 %"),
]


def table(r: dict) -> str:
    vs = r.get("vehicle_step", {})
    lang = {"compiled": "C", "python": "Python"}
    lines = [f"the vehicle steps in {lang.get(vs.get('in_process'), '?')} in-process ({vs.get('why', '?')}) "
             f"and in {lang.get(vs.get('fmu'), '?')} in its FMU",
             f"{'measure':44s} {'value':>12s}",
             f"{'(1) nominal, 5 FMUs (s wall)':44s} {r['fmu_wall_s']:12.2f}",
             f"{'    every call through pythonfmu (s)':44s} {r['fmu_wall_s_pythonfmu']:12.2f}",
             f"{'    the FMI 3.0 FMUs (s)':44s} {r['fmu3_wall_s']:12.2f}",
             f"{'    real-time factor':44s} {r['fmu_real_time_factor']:12.1f}",
             f"{'(2) in-process (s)':44s} {r['inprocess_wall_s']:12.2f}",
             f"{'(3) floor: 5 trivial FMUs (s)':44s} {r['floor_wall_s']:12.2f}",
             f"{'    every call through pythonfmu (s)':44s} {r['floor_wall_s_pythonfmu']:12.2f}",
             f"{'(4) libcosim on AresI.ssp (s)':44s} " + (f"{r['libcosim_wall_s']:12.2f}" if r["libcosim_wall_s"]
                                                         else f"{'n/a':>12s}"),
             f"{'(5) master, us/step: Ares-I / floor':44s} {r['master_us_per_step_aresi']:7.0f} / "
             f"{r['master_us_per_step_floor']:.0f}"]
    for n, d in r["per_step_us"].items():
        lines.append(f"{'    ' + n + ': do_step / get+set (us/step)':44s} {d['do_step']:7.0f} / {d['get_set']:.0f}")
    lines.append(f"{'(6) peak memory of a run (MB)':44s} {r['peak_rss_mb']:12.0f}")
    lines.append(f"{'(7) FMUs, recording every %g s (s)' % r['fmu_output_interval_s']:44s} "
                 f"{r['fmu_sparse_output_wall_s']:12.2f}")
    if r.get("per_call_us_floor_rcs"):
        lines.append(f"{'(9) one call into a trivial FMU (us):':44s}")
        for key, path in (("per_call_us_floor_rcs", "fast path"), ("per_call_us_floor_rcs_pythonfmu", "pythonfmu")):
            calls = r.get(key)
            if not calls:
                continue
            label = f"    {path}: GetReal / SetReal / DoStep"
            lines.append(f"{label:44s} {calls['fmi2GetReal']:7.2f} / {calls['fmi2SetReal']:.2f} / "
                         f"{calls['fmi2DoStep']:.2f}")
            label = f"    {path}: GetReal by fmpy's method"
            lines.append(f"{label:44s} {calls['fmi2GetReal_through_fmpy_method']:12.2f}")
    if r.get("c_host_system_fmu_loop_s") is not None:
        lines.append(f"{'(10) C host, AresISystem.fmu: steps (s)':44s} {r['c_host_system_fmu_loop_s']:12.2f}")
        lines.append(f"{'     and with loading and initializing (s)':44s} {r['c_host_system_fmu_total_s']:12.2f}")
    if "montecarlo" in r:
        mc = r["montecarlo"]
        lines.append(f"{'(8) Monte Carlo, runs/min: 1 / 2 workers':44s} {mc['workers_1']['runs_per_min']:7.2f} / "
                     f"{mc['workers_2']['runs_per_min']:.2f}")
        lines.append(f"{'    parallel efficiency on 2 workers':44s} {100 * mc['parallel_efficiency_2']:11.0f}%")
    lines.append("")
    for key, op, bound, text in TARGETS:
        v = r.get(key)
        if v is None:
            lines.append(f"n/a  {text}: not measured")
            continue
        ok = v <= bound if op == "<=" else v >= bound if op == ">=" else v < bound
        lines.append(f"{'met ' if ok else 'NOT '} {text}: {round(v, 3)}")
    return "\n".join(lines)


def main(args) -> int:
    from .system.builds import fmus_ready
    fmu_dir = fmus_ready(args.fmu_dir)
    quiet = args.quiet
    r = bench(fmu_dir, repeats=args.repeats, stop=args.stop_time, mc_runs=args.mc_runs,
              progress=(lambda m: None) if quiet else (lambda m: print(m, file=sys.stderr, flush=True)))
    r["peak_rss_self_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(table(r))
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(r, indent=2) + "\n")
        print(f"wrote {args.out}", file=sys.stderr)
    return 0
