"""When roll drift makes the baseline lose control: the linear onset (q4e below the 4.11 bound) and the
nonlinear one (the pointing error past 5 deg) of a roll-drift run, and a family of drift profiles.

The roll-drift scenario's own profile was chosen to cross 4.11 near 60 s (docs/decisions.md 15), so
its onset time says nothing about the model; what the dissertation claims independently of the
profile is that the nonlinear vehicle diverges soon after the linear criterion is crossed, and not
before. The family below tests that claim over drift torques and initial roll rates.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from aresi_cosim.analysis import rolldrift as rd

from ...cosim.errors import RunFailed
from ..runs.outcomes import pointing_error_deg
from ..system.scenarios import get_scenario

POINTING_LIMIT_DEG = 5.0
T_FROM_S = 30.0  # the roll error is checked after the vertical rise and the transition turn
# (label, held roll disturbance torque ft*lbf, initial extra roll rate rad/s); the scenario's is -600, 0
PROFILES = (("torque -300 ft*lbf", -300.0, 0.0), ("torque -600 ft*lbf (the scenario's)", -600.0, 0.0),
            ("torque -1200 ft*lbf", -1200.0, 0.0), ("torque -2400 ft*lbf", -2400.0, 0.0),
            ("torque +600 ft*lbf", 600.0, 0.0), ("roll rate -0.5 deg/s, no torque", 0.0, -0.5),
            ("roll rate -1 deg/s, no torque", 0.0, -1.0))


def onset(res) -> dict:
    """t_linear: the first time after T_FROM_S that |q4e| falls below the 4.11 bound with B(t) = K(t)
    Kd^2/Kp, K = T x_cg / Iyy of the run; t_nonlinear: the first time the pointing error (the angle
    between the commanded and the actual roll axis, from q2e, q3e) passes POINTING_LIMIT_DEG."""
    t41 = rd.TABLE_4_1
    k = res["vehicle.thrust"] * res["vehicle.x_cg"] / res["vehicle.Iyy"]
    crit = np.array([rd.q4e_critical(v) for v in k * t41["Kd"] ** 2 / t41["Kp"]])
    q4e = np.abs(res["controller.q4e"])
    after = res.time > T_FROM_S
    bad = (q4e < crit) & after
    pointing = pointing_error_deg(res)
    dv = (pointing > POINTING_LIMIT_DEG) & after
    roll_error = 2.0 * np.degrees(np.arccos(np.clip(q4e, 0.0, 1.0)))
    i_nl = int(np.flatnonzero(dv)[0]) if dv.any() else None
    return {"t_linear_s": float(res.time[np.flatnonzero(bad)[0]]) if bad.any() else None,
            "t_nonlinear_s": None if i_nl is None else float(res.time[i_nl]),
            "roll_error_at_divergence_deg": None if i_nl is None else float(roll_error[i_nl]),
            "time": res.time, "q4e": q4e, "critical": crit, "pointing_deg": pointing}


def profile_runs(stop_time: float = 100.0, progress=lambda m: None) -> tuple[list[dict], list[dict]]:
    """Each profile of PROFILES flown on the roll-drift scenario (in-process): a row per profile (its
    onsets, the lag, the roll error at divergence) and the onset() of each, with its time series."""
    from ..runs.runner import run
    base = get_scenario("roll-drift")
    out, series = [], []
    for label, torque, rate_deg_s in PROFILES:
        progress(f"roll drift, {label} ...")
        sc = dataclasses.replace(base, name=f"roll-drift ({label})",
                                 held={**base.held, ("rcs", "T_disturbance"): torque})
        over = {"vehicle": {"omega0_extra_p": float(np.radians(rate_deg_s))}}
        try:
            res = run(sc, overrides=over, stop_time=stop_time, backend="inprocess")
        except RunFailed as exc:  # a vehicle that has lost control may come down before the stop time
            res = exc.partial_results
        o = onset(res)
        series.append(o)
        lag = None if None in (o["t_linear_s"], o["t_nonlinear_s"]) else o["t_nonlinear_s"] - o["t_linear_s"]
        out.append({"profile": label, "torque_ftlbf": torque, "initial_roll_rate_deg_s": rate_deg_s,
                    "t_linear_s": o["t_linear_s"], "t_nonlinear_s": o["t_nonlinear_s"], "lag_s": lag,
                    "roll_error_at_divergence_deg": o["roll_error_at_divergence_deg"],
                    "stop_time_s": stop_time})
    return out, series


def verdict(row: dict, within_s: float) -> str:
    """The profile-free claim for one run: "holds" (no divergence without the 4.11 crossing; after a
    crossing, divergence within `within_s` seconds and not before it), "fails", or "open" (the run
    crosses within `within_s` of its end and has not diverged yet)."""
    t_lin, t_nl = row["t_linear_s"], row["t_nonlinear_s"]
    if t_lin is None:
        return "holds" if t_nl is None else "fails"
    if t_nl is None:
        return "open" if t_lin > row["stop_time_s"] - within_s else "fails"
    return "holds" if 0.0 <= t_nl - t_lin <= within_s else "fails"
