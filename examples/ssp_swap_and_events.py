"""Drive the component set from a script: run the exported Ares-I SSP, swap a degraded RCS into
the rcs role, and fail the RCS mid-flight with an event. Builds the FMUs first if they are missing,
and writes the SSP it runs into the current folder (example.ssp).

Usage: python examples/ssp_swap_and_events.py [--fmu-dir DIR]
"""

import argparse
from pathlib import Path

import numpy as np

from aresi_cosim import System, run
from aresi_cosim.orchestrator.aresi import export_ssp, fmus_ready


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu-dir", type=Path, help="folder of the FMUs (default: fmus/ of a checkout, or the user's cache)")
    a = ap.parse_args()
    fmu_dir = fmus_ready(a.fmu_dir)  # built now if need be
    ssp = export_ssp(Path("example.ssp"), fmu_dir=fmu_dir)
    # 1. any SSP system: here the Ares-I one that build_fmus.py writes
    with System.from_ssp(ssp) as system:
        res = system.simulate(stop_time=20.0, step=0.01, record={"vehicle": ["altitude", "mach"]})
    print(f"SSP run: altitude {res['vehicle.altitude'][-1]:.0f} {res.units['vehicle.altitude']} at 20 s")

    # 2. a role swapped for another FMU, checked against the role before step 0
    deg = run("nominal", stop_time=20.0, swaps={"rcs": fmu_dir / "AresiRCSDegraded.fmu"}, fmu_dir=fmu_dir)
    print(f"degraded RCS: largest roll torque {np.abs(deg['rcs.T_rcs']).max():.0f} ft*lbf")

    # 3. an event: the ideal RCS fails at 10 s, during the roll maneuver (its authority set to 0)
    fail = run("nominal", stop_time=20.0, fmu_dir=fmu_dir,
               events=[{"time": 10.0, "set": "rcs.T_max", "value": 0.0}])
    print(f"RCS failed at 10 s: peak roll rate {np.degrees(np.abs(fail['vehicle.p'])).max():.2f} deg/s, "
          f"events applied: {fail.events}")


if __name__ == "__main__":
    main()
