"""Run the nominal ascent and the design-wind case through the Python API and compare them.

Usage: python examples/run_nominal_and_wind.py [--backend fmu|inprocess] [--fmu-dir DIR]
(fmu, the default as for `aresi run`, builds the FMUs first if they are missing; inprocess runs the
same wrapper classes in this process, the same numbers in about half the time)
"""

import argparse
from pathlib import Path

from aresi_cosim import run
from aresi_cosim.orchestrator.aresi.runs.results import summary_of


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--backend", default="fmu", choices=["fmu", "inprocess"])
    ap.add_argument("--fmu-dir", type=Path, help="folder of the FMUs (default: fmus/ of a checkout, or the user's cache)")
    a = ap.parse_args()
    for name in ("nominal", "wind"):
        # the run summary's outcomes: alpha and Q-alpha count only the points in flight (on the pad the
        # air speed is the wind's and alpha reads anything up to 90 deg)
        s = summary_of(run(name, backend=a.backend, fmu_dir=a.fmu_dir))
        loc = "none" if s["t_loss_of_control_s"] is None else f"at {s['t_loss_of_control_s']:g} s"
        print(f"{name:8s} max Q {s['max_qbar_psf']:6.1f} psf  max Q-alpha {s['max_q_alpha_psf_deg']:7.1f} psf deg  "
              f"max |alpha| {s['max_abs_alpha_deg']:5.2f} deg  max gimbal {s['max_abs_gimbal_deg']:5.2f} deg  "
              f"loss of control: {loc}")


if __name__ == "__main__":
    main()
