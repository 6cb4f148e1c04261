"""Run the nominal ascent and the design-wind case through the Python API and compare them.

Usage: python examples/run_nominal_and_wind.py [--backend fmu|inprocess]
(the fmu backend builds the FMUs first if they are missing)
"""

import argparse
import math

import numpy as np

from orchestrator.aresi import nominal_outcomes, run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", default="inprocess", choices=["fmu", "inprocess"])
    a = ap.parse_args()
    for name in ("nominal", "wind"):
        r = run(name, backend=a.backend)
        o = nominal_outcomes(r)
        qa = np.max(r["vehicle.qbar"] * np.hypot(r["vehicle.alpha"], r["vehicle.beta"])) * 180 / math.pi
        print(f"{name:8s} max Q {o['max_qbar_psf']:6.1f} psf  max Q-alpha {qa:7.1f} psf deg  "
              f"max |alpha| {math.degrees(np.max(np.abs(r['vehicle.alpha']))):5.2f} deg  "
              f"max gimbal {o['max_abs_gimbal_deg']:5.2f} deg  loss of control: {o['t_loss_of_control_s']}")


if __name__ == "__main__":
    main()
