"""Run results on disk: results.csv (time, then instance.variable columns), summary.json, units."""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from .aresi import nominal_outcomes
from .system import Results


def units_of(res: Results) -> dict:
    return {"time": "s", **{k: res.units.get(k, "") for k in res.columns}}


def json_safe(x):
    """JSON has no NaN: report a value the run did not reach as null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: json_safe(v) for k, v in x.items()}
    if isinstance(x, list):
        return [json_safe(v) for v in x]
    return x


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".part")
    tmp.write_text(text)
    os.replace(tmp, path)


class CsvSink:
    """Streams results.csv as the run goes: a valid CSV up to the last completed communication
    point, whatever stops the run. Flushed every `flush_every` rows and at close."""

    def __init__(self, out_dir: Path, flush_every: int = 100):
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        for stale in ("results.csv", "summary.json"):  # never leave a previous run's files looking current
            (self.out_dir / stale).unlink(missing_ok=True)
        self.f = open(self.out_dir / "results.csv", "w", buffering=1 << 16)
        self.n = 0
        self.flush_every = flush_every

    def header(self, names) -> None:
        self.f.write(",".join(["time", *names]) + "\n")
        self.f.flush()

    def row(self, t: float, values) -> None:
        line = ",".join(f"{v:.10g}" for v in (t, *values)) + "\n"
        self.n += 1
        self.f.write(line)
        if self.n % self.flush_every == 0:
            self.f.flush()

    def close(self) -> None:
        if not self.f.closed:
            self.f.flush()
            self.f.close()


def summary_of(res: Results, complete: bool = True, error: str | None = None) -> dict:
    """The run summary (what summary.json holds), JSON-ready: NaN as None."""
    if len(res.time) == 0:
        return json_safe({"scenario": res.scenario, "complete": False, "error": error, "stop_time_s": None,
                       "events": [], "fmu_sha256": res.checksums,
                          "fmu_log": res.fmu_log})
    o = nominal_outcomes(res)
    return json_safe({
        "scenario": res.scenario,
        "complete": complete,
        "error": error,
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
        "events": res.events,
        "fmu_sha256": res.checksums,
        "fmu_log": res.fmu_log,
        "units": units_of(res),
    })


def write_results(res: Results, out_dir: Path, streamed: bool = False, complete: bool = True,
                  error: str | None = None) -> dict:
    """Write summary.json (and results.csv, unless it was streamed)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    keys = list(res.columns)
    if not streamed:
        data = np.column_stack([res.time] + [res.columns[k] for k in keys])
        tmp = out_dir / "results.csv.part"
        np.savetxt(tmp, data, delimiter=",", header=",".join(["time"] + keys), comments="", fmt="%.10g")
        os.replace(tmp, out_dir / "results.csv")
    summary = summary_of(res, complete, error)
    _atomic_write(out_dir / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary


def write_system_summary(res: Results, out_dir: Path, complete: bool = True, error: str | None = None) -> dict:
    """summary.json of a general (SSP) system: the run's set-up and each recorded signal's final value."""
    out_dir = Path(out_dir)
    n = len(res.time)
    summary = json_safe({
        "system": res.scenario,
        "complete": complete,
        "error": error,
        "backend": res.backend,
        "step_size_s": res.step,
        "stop_time_s": float(res.time[-1]) if n else None,
        "wall_time_s": res.wall_time_s,
        "events": res.events,
        "fmu_sha256": res.checksums,
        "fmu_log": res.fmu_log,
        "final_values": {k: float(v[-1]) for k, v in res.columns.items()} if n else {},
        "units": units_of(res),
    })
    _atomic_write(out_dir / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary
