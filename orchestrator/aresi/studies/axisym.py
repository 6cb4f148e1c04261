"""The axisymmetric rigid body of chapters 4.3.3 and 5 flown with the flight controller: the cases of
Table 4.4 (no spin) and Table 5.3 (p = 0.005 rad/s), what each run does, and the figures of both.

The controller is the flight-controller component itself (PD law, no filters, no integral, no roll
loop); the plant is components.axisym, which has no FMU (it exists only for these studies).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aresi_cosim.analysis import rolldrift as rd
from aresi_cosim.components.axisym.plant import AxisymmetricBody
from aresi_cosim.components.controller.baseline import BaselineController

from ...cosim.master import Master
from ...cosim.wiring import Connection, Wiring
from ..runs import run_cache

# Table 4.4: initial (q1, q2, q3, q4), p = 0, the original law
TABLE_4_4 = {1: (0.0, 0.01, 0.01, 0.9999), 2: (0.5, 0.01, 0.01, 0.8659), 3: (0.85, 0.01, 0.01, 0.5266)}
# Table 5.3: initial (q1, q2, q3, q4) with q = r = 0, p = 0.005 rad/s; case 1 the original law, 2 the modified
TABLE_5_3 = {1: ((0.7769, 0.0598, 0.0, 0.6268), 0), 2: ((0.7769, 0.0598, 0.0, 0.6268), 3)}
SPIN_5_3 = 0.005  # rad/s
# The 4.11 bound at the Table 4.1 point: M is linearly unstable for q4 below it (Figure 4.11)
Q4E_CRITICAL = rd.q4e_critical(0.9595)
COLUMNS = ("time", "q1", "q2", "q3", "q4", "p", "q", "r", "delta_y", "delta_z", "lambda")


class _Slave:
    """A component model as a master's slave, without an FMU (the plant has no wrapper)."""

    def __init__(self, model):
        self.model = model
        itf = model.interface
        self.inputs = [v.name for v in itf.inputs]
        self.outputs = [v.name for v in itf.outputs]
        self.feedthrough_inputs = {d for v in itf.outputs for d in v.depends_on}

    def set(self, names, values):
        for n, v in zip(names, values):
            setattr(self.model, n, v)

    def get(self, names):
        return [getattr(self.model, n) for n in names]

    def enter_initialization(self, t0):
        self.t0 = t0

    def exit_initialization(self):
        self.model.initialize(self.t0)

    def evaluate(self):
        self.model.evaluate()

    def step(self, t, h):
        self.model.step(t, h)


@run_cache.kept
@dataclass
class Run:
    """One run: every column of COLUMNS as an array (time in s, quaternion 1, rates rad/s, gimbal rad)."""

    data: np.ndarray
    label: str

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[:, COLUMNS.index(name)]


def run_case(q0, p0: float = 0.0, mode: int = 0, t_end: float = 300.0, h: float = 0.01, label: str = "",
             rates=(0.0, 0.0), torque: float = 0.0) -> Run:
    """Fly the plant from quaternion q0, spin p0 and transverse rates (q, r) (rad/s) with the
    controller's law `mode` (0: the original law 4.2, 3: the modified law 5.15), the command the
    identity quaternion; `torque` (ft*lbf) about the symmetry axis makes the spin rate change along the
    run. With ARESI_RUN_CACHE set, an identical run flown before is read back (run_cache)."""
    parts = {"q0": [float(x) for x in q0], "p0": float(p0), "mode": int(mode), "t_end": float(t_end), "h": float(h)}
    if any(rates):  # the key of a run from rest stays what it was
        parts["rates"] = [float(x) for x in rates]
    if torque:
        parts["torque"] = float(torque)
    run = run_cache.cached("axisym", parts, lambda: _fly(q0, p0, mode, t_end, h, rates, torque))
    return Run(run.data, label)


M2_RUN_S = 200.0  # the run started on M2 (Figures 5.3-5.9): about 22 periods of its 2 pi / omega = 9.0 s
# its step: the controller holds its command over each step, and the run's departure from M2 shrinks with it;
# at the tables' 20 ms |(q, r)| / |(q2, q3)| wanders 0.4 % from |tau|, at 2 ms 0.07 % (the figures' captions)
M2_STEP_S = 0.002


def m2_start(phase: float = 0.0):
    """The state on M2 (5.9-5.13, Table 5.1's constants): q1 = c1, q4 = -c4 of 5.13b, (q2, q3) of length R
    at `phase` (rad) and (q, r) = tau rot(theta) (q2, q3) of 5.12. 5.13b as printed gives c4 = -0.6268,
    but the body flown from there leaves at once, and from q4 = +0.6268 it stays (tests/aresi/
    test_axisym_command.py): the sign of 5.13b is the misprint, Table 5.2's positive c4 the right one."""
    m = m2()
    q2, q3 = m["R"] * math.cos(phase), m["R"] * math.sin(phase)
    th = math.radians(m["theta_deg"])
    q = m["tau"] * (math.cos(th) * q2 + math.sin(th) * q3)
    r = m["tau"] * (-math.sin(th) * q2 + math.cos(th) * q3)
    return (float(m["c1"]), q2, q3, -float(m["c4"])), (q, r)


def _fly(q0, p0, mode, t_end, h, rates=(0.0, 0.0), torque=0.0) -> Run:
    plant = AxisymmetricBody(q1_0=q0[0], q2_0=q0[1], q3_0=q0[2], q4_0=q0[3], p_0=p0, q_0=rates[0], r_0=rates[1])
    ctrl = BaselineController(mode=mode, nmp_filters=0, Kiy=0.0, Kpx=0.0, Kdx=0.0)
    conns = [Connection("plant", n, "controller", m) for n, m in
             (("q1", "q1m"), ("q2", "q2m"), ("q3", "q3m"), ("q4", "q4m"), ("p", "pm"), ("q", "qm"), ("r", "rm"))]
    conns += [Connection("controller", "delta_y_cmd", "plant", "delta_y_cmd"),
              Connection("controller", "delta_z_cmd", "plant", "delta_z_cmd")]
    held = {("controller", "q1c"): 0.0, ("controller", "q2c"): 0.0, ("controller", "q3c"): 0.0,
            ("controller", "q4c"): 1.0, ("plant", "T_rcs"): float(torque),
            # the air-data inputs of the angle-of-attack option (off: K_alpha = 0); this plant has no air
            ("controller", "alpha_m"): 0.0, ("controller", "beta_m"): 0.0, ("controller", "v_rel_m"): 0.0}
    rows = []

    def observe(t, _master):
        rows.append((t, plant.q1, plant.q2, plant.q3, plant.q4, plant.p, plant.q, plant.r, ctrl.delta_y_cmd,
                     ctrl.delta_z_cmd, ctrl.lam))

    Master({"plant": _Slave(plant), "controller": _Slave(ctrl)}, Wiring(conns, held), "jacobi").run(
        0.0, t_end, h, observe)
    return Run(np.array(rows), "")


def table44_runs(t_end: float = 300.0) -> dict:
    return {k: run_case(q0, 0.0, 0, t_end, label=f"Table 4.4 case {k}") for k, q0 in TABLE_4_4.items()}


def table53_runs(t_end: float = 1500.0) -> dict:
    # 0.02 s: the slow libration about M2 needs 1500 s; the PD loop's fastest pole is near 1 rad/s
    return {k: run_case(q0, SPIN_5_3, mode, t_end, h=0.02, label=f"Table 5.3 case {k}")
            for k, (q0, mode) in TABLE_5_3.items()}


# Section 5.4: the modified law 5.15 has "no restriction on the spinning rate p" and works "even if p
# keeps changing due to some disturbance torque", from "an arbitrary initial orientation". Each case:
# (label, q0, p0 in rad/s, torque about the symmetry axis in ft*lbf); a torque of Ix dp / 1500 s changes
# p by dp over the run.
_IX = AxisymmetricBody.interface.by_name["Ix"].start  # slug*ft^2, the plant's (Table 4.1)
_FAR = (0.0, 0.95, 0.0, 0.3122)  # the symmetry axis 144 deg from the command
SPIN_RATES_5_4 = (
    ("p = 0.05 rad/s", TABLE_5_3[2][0], 0.05, 0.0),
    ("p = 0.5 rad/s", TABLE_5_3[2][0], 0.5, 0.0),
    ("p = -0.05 rad/s", TABLE_5_3[2][0], -0.05, 0.0),
    ("p from 0.005 to 0.105 rad/s (a torque)", TABLE_5_3[2][0], 0.005, _IX * 0.1 / 1500.0),
    ("144 deg off, p from 0.05 to -0.15 rad/s (a torque)", _FAR, 0.05, -_IX * 0.2 / 1500.0),
)


def spin_rate_runs(t_end: float = 1500.0) -> dict:
    """{label: (modified-law run, original-law run)} of SPIN_RATES_5_4, at Table 5.3's step."""
    return {label: tuple(run_case(q0, p0, mode, t_end, h=0.02, label=label, torque=tq) for mode in (3, 0))
            for label, q0, p0, tq in SPIN_RATES_5_4}


def lyapunov_outcome(run: Run, gimbal_limit: float) -> dict:
    """Whether V of 5.17 never increases along a run (5.19), over every step and over the steps on which
    neither gimbal command is at its limit (5.19 is derived for the law unclipped)."""
    v = lyapunov_5_17(run)
    dv = np.diff(v)
    free = (np.abs(run["delta_y"][:-1]) < gimbal_limit) & (np.abs(run["delta_z"][:-1]) < gimbal_limit)
    return {"never_increases": bool(np.all(dv <= 1e-9)),
            "never_increases_unsaturated": bool(np.all(dv[free] <= 1e-9)),
            "largest_increase": float(dv.max()), "steps_saturated": int(np.count_nonzero(~free)),
            "end_over_start": float(v[-1] / v[0])}


def sign_changes(x: np.ndarray, floor: float) -> int:
    """Sign changes of x among its points larger than floor in magnitude (rounding noise is not)."""
    x = x[np.abs(x) > floor]
    return int(np.count_nonzero(np.diff(np.sign(x)) != 0))


def table44_outcome(run: Run, q0) -> dict:
    """What a Table 4.4 run does: where it ends (in M: q2 = q3 = q = r = 0, eq 4.20), the q1 it keeps,
    whether it oscillates (q2 changes sign at least 4 times and grows past 5 times its start)."""
    end = run.data[-1]
    residual = float(max(abs(end[2]), abs(end[3]), abs(end[6]), abs(end[7])))
    growth = float(np.max(np.abs(run["q2"])) / abs(q0[1]))
    changes = sign_changes(run["q2"], 1e-3 * abs(q0[1]))
    return {"in_M_at_end": residual < 2e-3, "end_residual": residual, "q1_end": float(end[1]),
            "q4_end": float(end[4]), "q2_sign_changes": changes, "q2_growth": growth,
            "oscillates": changes >= 4 and growth > 5.0,
            "ends_in_stable_part": abs(float(end[4])) >= Q4E_CRITICAL - 1e-3}


def table53_outcome(run: Run, t_from: float = 200.0) -> dict:
    """What a Table 5.3 run does after t_from: the radius |(q2, q3)| and its minimum, the ratio
    |(q, r)| / |(q2, q3)| and q1 (to compare with M2 of 5.13), and the residual at the end (M1: q2 = q3 =
    q = r = 0)."""
    tail = run.data[run["time"] >= t_from]
    rq = np.hypot(tail[:, 2], tail[:, 3])
    rw = np.hypot(tail[:, 6], tail[:, 7])
    end = run.data[-1]
    ratio = rw / np.maximum(rq, 1e-300)
    return {"radius_mean": float(rq.mean()), "radius_min": float(rq.min()), "rate_ratio_mean": float(ratio.mean()),
            "rate_ratio_spread": float(np.abs(ratio / ratio.mean() - 1).max()), "q1_mean": float(tail[:, 1].mean()),
            "q1_spread": float(np.abs(tail[:, 1] - tail[:, 1].mean()).max()),
            "end_residual": float(max(abs(end[2]), abs(end[3]), abs(end[6]), abs(end[7]))), "from_s": t_from}


def m2() -> dict:
    t = rd.TABLE_5_1
    return rd.oscillation_m2(t["a"], t["p"], t["Kp_hat"], t["Kd_hat"])


def lyapunov_5_17(run: Run, khat_p: float = rd.TABLE_5_1["Kp_hat"]) -> np.ndarray:
    lam = run["lambda"]
    return ((run["q"] ** 2 + run["r"] ** 2) / (2 * khat_p) + (run["q1"] - np.sin(lam / 2)) ** 2 + run["q2"] ** 2
            + run["q3"] ** 2 + (run["q4"] - np.cos(lam / 2)) ** 2)


def euler_deg(run: Run) -> np.ndarray:
    """Euler angles 1-2-3 (the vehicle's convention) in degrees, unwrapped, one row per point."""
    from ..runs.plots import euler_unwrapped_deg
    return euler_unwrapped_deg(run.data[:, 1:5])

