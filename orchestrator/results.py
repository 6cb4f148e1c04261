"""Run results on disk: results.csv (time, then instance.variable columns), summary.json, units."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from .aresi import MODEL_CLASSES, Results, nominal_outcomes


def units_of(columns) -> dict:
    units = {"time": "s"}
    for key in columns:
        inst, var = key.split(".", 1)
        units[key] = MODEL_CLASSES[inst].interface.by_name[var].unit
    return units


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)


def write_results(res: Results, out_dir: Path) -> dict:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    keys = list(res.columns)
    data = np.column_stack([res.time] + [res.columns[k] for k in keys])
    tmp = out_dir / "results.csv.part"
    np.savetxt(tmp, data, delimiter=",", header=",".join(["time"] + keys), comments="", fmt="%.10g")
    os.replace(tmp, out_dir / "results.csv")
    o = nominal_outcomes(res)
    summary = {
        "scenario": res.scenario,
        "backend": getattr(res, "backend", "inprocess"),
        "step_size_s": res.step,
        "stop_time_s": float(res.time[-1]),
        "wall_time_s": res.wall_time_s,
        "max_qbar_psf": o["max_qbar_psf"],
        "t_max_qbar_s": o["t_max_qbar_s"],
        "max_q_alpha_psf_deg": float(np.max(res["vehicle.qbar"] * np.hypot(res["vehicle.alpha"], res["vehicle.beta"]))
                                     * 180 / math.pi),
        "mach_final": float(res["vehicle.mach"][-1]),
        "altitude_final_ft": float(res["vehicle.altitude"][-1]),
        "launch_azimuth_deg": o["launch_azimuth_deg"],
        "roll_maneuver_deg": o["roll_maneuver_deg"],
        "max_abs_gimbal_deg": o["max_abs_gimbal_deg"],
        "max_abs_alpha_deg": math.degrees(float(np.max(np.abs(res["vehicle.alpha"])))),
        "max_abs_beta_deg": math.degrees(float(np.max(np.abs(res["vehicle.beta"])))),
        "loss_of_control": o["t_loss_of_control_s"] is not None,
        "t_loss_of_control_s": o["t_loss_of_control_s"],
        "max_bending_rotation_deg": o["max_bending_rotation_deg"],
        "units": units_of(keys),
    }
    _atomic_write(out_dir / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary
