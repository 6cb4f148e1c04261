"""The Ares-I run summary (summary.json): the outcomes a GNC engineer reads first."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ...cosim.results import atomic_write, json_safe, units_of, write_csv
from ...cosim.system import Results
from .outcomes import OUTCOME_SIGNALS, in_flight, loss_of_control, nominal_outcomes, roll_maneuver_deg


# (summary key, label, unit, format) of the outcome table (the terminal and the report), in the order a GNC
# engineer reads them
OUTCOMES = [
    ("max_qbar_psf", "max dynamic pressure", "psf", "{:,.1f}"),
    ("t_max_qbar_s", "  at", "s", "{:.2f}"),
    ("max_q_alpha_psf_deg", "max Q-alpha (in flight)", "psf*deg", "{:,.0f}"),
    ("max_abs_alpha_deg", "max |alpha| (in flight)", "deg", "{:.2f}"),
    ("max_abs_beta_deg", "max |beta| (in flight)", "deg", "{:.2f}"),
    ("max_abs_gimbal_deg", "max |gimbal|", "deg", "{:.2f}"),
    ("mach_final", "final Mach", "-", "{:.3f}"),
    ("altitude_final_ft", "final altitude", "ft", "{:,.0f}"),
    ("launch_azimuth_deg", "launch azimuth", "deg", "{:.3f}"),
    ("roll_maneuver_deg", "roll maneuver flown", "deg", "{:.2f}"),
    ("roll_maneuver_command_deg", "  commanded", "deg", "{:.2f}"),
    ("max_bending_rotation_deg", "max bending rotation", "deg", "{:.3f}"),
    ("t_loss_of_control_s", "loss of control at", "s", "{:.2f}"),
]


# The unit of each number of the run summary (the Monte Carlo statistics use the same): the outcome
# table's, and the run's span; a number without one is written "-", as the outcome table writes it.
SUMMARY_UNITS = {**{k: unit for k, _, unit, _ in OUTCOMES}, "stop_time_s": "s", "outcomes_until_s": "s"}
# The signals `aresi compare` lists first, after the outcomes: the envelope (altitude, Mach, Q), the
# air angles, the gimbal, the attitude; then the rest, out of tolerance first
COMPARE_PRIORITY = ["vehicle.altitude", "vehicle.mach", "vehicle.qbar", "vehicle.v_rel", "vehicle.alpha",
                    "vehicle.beta", "vehicle.delta_y", "vehicle.delta_z", "vehicle.q1", "vehicle.q2", "vehicle.q3",
                    "vehicle.q4", "controller.q?e", "vehicle.p", "vehicle.q", "vehicle.r"]
# What each number of the summary is, as the terminal's outcome table names it
SUMMARY_LABELS = {**{k: label.strip() for k, label, _, _ in OUTCOMES}, "t_max_qbar_s": "time of max dynamic pressure",
                  "roll_maneuver_command_deg": "roll maneuver commanded", "stop_time_s": "stop time",
                  "outcomes_until_s": "outcomes until"}


def _max_in_flight(x: np.ndarray, flying: np.ndarray) -> float:
    """The largest value, in degrees, over the points in flight (NaN if there are none)."""
    return math.degrees(float(np.max(x[flying]))) if flying.any() else float("nan")


def summary_of(res: Results, complete: bool = True, error: str | None = None, variant: dict | None = None) -> dict:
    """The run summary (what summary.json holds), JSON-ready: NaN as None. variant: how the run
    differs from its scenario ({"swaps": {role: {"file", "sha256"}}, "overrides": {...}}); by default
    what the run itself records of it (runner.variant_of)."""
    if variant is None:
        variant = getattr(res, "variant", None) or {}
    if len(res.time) == 0:
        return json_safe({"scenario": res.scenario, "variant": variant or {}, "complete": False, "error": error,
                          "stop_time_s": None, "events": [], "fmu_sha256": res.checksums, "fmu_log": res.fmu_log})
    head = {"scenario": res.scenario, "variant": variant or {}, "complete": complete, "error": error,
            "backend": getattr(res, "backend", "inprocess"), "step_size_s": res.step,
            "stop_time_s": float(res.time[-1]), "wall_time_s": res.wall_time_s}
    tail = {"components": getattr(res, "components", {}), "held_inputs": getattr(res, "held", {}),
            "events": res.events, "warnings": getattr(res, "warnings", []), "fmu_sha256": res.checksums,
            "fmu_log": res.fmu_log, "units": units_of(res)}
    missing = [k for k in OUTCOME_SIGNALS if k not in res.columns]
    if missing:  # a run that recorded chosen signals only (--record)
        more = f" and {len(missing) - 3} more" if len(missing) > 3 else ""
        return json_safe({**head, "outcomes": f"not computed: the run did not record {', '.join(missing[:3])}{more}",
                          **tail})
    # A vehicle that has lost control tumbles: what it does afterwards (alpha near 180 deg, the Mach
    # number of a falling body) is no outcome of the flight, so the outcomes end at the loss of control.
    t_loc = loss_of_control(res)
    flown = res.until(t_loc) if t_loc is not None else res
    o = nominal_outcomes(flown)
    flying = in_flight(flown)
    window = {"outcomes_until_s": float(flown.time[-1])}
    if t_loc is not None and res.time[-1] > t_loc:
        window["outcomes_note"] = (f"the outcomes are those up to the loss of control at {t_loc:g} s; the run "
                                   f"went on to {float(res.time[-1]):g} s")
    stopped = getattr(res, "stopped", None)
    if stopped:
        window["stopped"] = f"the run was ended at t = {stopped[0]:g} s: {stopped[1]}"
    res = flown
    return json_safe({
        **head,
        **window,
        "max_qbar_psf": o["max_qbar_psf"],
        "t_max_qbar_s": o["t_max_qbar_s"],
        # alpha, beta and Q-alpha extremes over the points in flight only (outcomes.in_flight)
        "max_q_alpha_psf_deg": _max_in_flight(res["vehicle.qbar"] * np.hypot(res["vehicle.alpha"],
                                                                              res["vehicle.beta"]), flying),
        "mach_final": float(res["vehicle.mach"][-1]),
        "altitude_final_ft": float(res["vehicle.altitude"][-1]),
        "launch_azimuth_deg": o["launch_azimuth_deg"],
        # the roll the vehicle flew in the transition turn, and guidance's command beside it
        "roll_maneuver_deg": roll_maneuver_deg(flown),
        "roll_maneuver_command_deg": o["roll_maneuver_deg"],
        "max_abs_gimbal_deg": o["max_abs_gimbal_deg"],
        "max_abs_alpha_deg": _max_in_flight(np.abs(res["vehicle.alpha"]), flying),
        "max_abs_beta_deg": _max_in_flight(np.abs(res["vehicle.beta"]), flying),
        "loss_of_control": o["t_loss_of_control_s"] is not None,
        "t_loss_of_control_s": o["t_loss_of_control_s"],
        "max_bending_rotation_deg": o["max_bending_rotation_deg"],
        **tail,
    })


def write_results(res: Results, out_dir: Path, streamed: bool = False, complete: bool = True,
                  error: str | None = None, variant: dict | None = None, extra: dict | None = None) -> dict:
    """Write summary.json (and results.csv, unless it was streamed). extra: more fields (the run id
    and the files the run wrote)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if not streamed:
        write_csv(res, out_dir)
    summary = {**summary_of(res, complete, error, variant), **(extra or {})}
    atomic_write(out_dir / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary
