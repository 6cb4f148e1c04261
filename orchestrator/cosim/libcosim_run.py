"""Run an SSP system in libcosim (libcosimpy) and print the final values of chosen outputs as JSON.

  python -m aresi_cosim.orchestrator.cosim.libcosim_run SYSTEM.ssp --stop-time T --get vehicle.altitude,vehicle.q1

A cross-check of our master against another FMI importer, run in its own process: libcosim
loads the same FMU binaries, and a crash of either stays out of the caller. libcosim counts time
in integer nanoseconds and steps every FMU from the outputs of the previous step, transferring
values between FMUs during initialisation as well.
"""

from __future__ import annotations

import argparse
import json
import sys
import time


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m aresi_cosim.orchestrator.cosim.libcosim_run")
    ap.add_argument("ssp")
    ap.add_argument("--stop-time", type=float, required=True, help="s")
    ap.add_argument("--get", required=True, help="comma-separated INSTANCE.VARIABLE outputs")
    a = ap.parse_args(argv)
    try:
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimObserver import CosimObserver
        from libcosimpy._internal import get_last_error_message
    except ImportError:
        print("libcosim_run: libcosimpy is not installed (pip install libcosimpy)", file=sys.stderr)
        return 2
    log_output_level(CosimLogLevel.ERROR)
    t0 = time.perf_counter()
    try:
        ex = CosimExecution.from_ssp_file(a.ssp)
    except AssertionError:
        print(f"libcosim_run: {a.ssp}: {get_last_error_message()}", file=sys.stderr)
        return 1
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    wanted: dict = {}
    for key in a.get.split(","):
        inst, _, var = key.partition(".")
        wanted.setdefault(inst, []).append(var)
    refs = {}
    for inst, names in wanted.items():
        idx = ex.slave_index_from_instance_name(inst)
        vrs = {(v.name.decode() if isinstance(v.name, bytes) else v.name): v.reference for v in ex.slave_variables(idx)}
        refs[inst] = (idx, [vrs[n] for n in names])
    setup = time.perf_counter() - t0
    t1 = time.perf_counter()
    if not ex.simulate_until(int(round(a.stop_time * 1e9))):
        print(f"libcosim_run: simulation failed: {get_last_error_message()}", file=sys.stderr)
        return 1
    wall = time.perf_counter() - t1
    values: dict[str, float] = {}
    for inst, (idx, vr) in refs.items():
        for n, v in zip(wanted[inst], obs.last_real_values(idx, vr)):
            values[f"{inst}.{n}"] = v
    out = {"setup_s": setup, "wall_time_s": wall, "values": values}
    print(json.dumps(out))
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
