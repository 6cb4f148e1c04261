"""Where the time of a run through the FMUs goes: FMI calls per communication step, by FMU and
function, and the Python functions with the most time of their own (cProfile; the FMUs' Python runs
in this process, so their model code is profiled too).

  python3 tools/profile_fmi_calls.py [--stop-time 20] [--top 25]

Counts do not depend on the machine; the times under cProfile are inflated by the profiler and are
for ranking only (aresi bench gives the real ones)."""

from __future__ import annotations

import argparse
import collections
import cProfile
import pstats

import fmpy.fmi1

from aresi_cosim.orchestrator.aresi import run
from aresi_cosim.orchestrator.aresi.system.catalogue import NOMINAL_STEP_S


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop-time", type=float, default=20.0, help="simulated seconds (s)")
    ap.add_argument("--top", type=int, default=25, help="functions to list")
    args = ap.parse_args()
    counts: collections.Counter = collections.Counter()
    call = fmpy.fmi1._FMU._call  # every fmi2 function of fmpy's FMU2 classes goes through it

    def counted(self, fname, *a):
        counts[(self.instanceName, fname)] += 1
        return call(self, fname, *a)
    fmpy.fmi1._FMU._call = counted
    run("nominal", stop_time=1.0, backend="fmu")  # extract and load once, outside the profile
    counts.clear()
    prof = cProfile.Profile()
    prof.enable()
    run("nominal", stop_time=args.stop_time, backend="fmu")
    prof.disable()
    fmpy.fmi1._FMU._call = call
    steps = args.stop_time / NOMINAL_STEP_S
    per_step = {k: v / steps for k, v in counts.items() if v >= steps}
    print(f"FMI calls per communication step ({steps:.0f} steps): {sum(per_step.values()):.1f}")
    for (inst, fname), n in sorted(per_step.items(), key=lambda kv: -kv[1]):
        print(f"  {inst:11s} {fname:16s} {n:5.2f}")
    pstats.Stats(prof).sort_stats("tottime").print_stats(args.top)


if __name__ == "__main__":
    main()
