"""The Ares-I system: its five roles, their wiring, scenarios, and a run through the master.

The instance names are the role names. The controller reads the flex/sensor
role's measurements, never the vehicle's truth; with `flex.modes_enabled = 0`
those are the truth (ideal sensors, the rigid vehicle).
"""

from __future__ import annotations

import importlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from components.common.quaternion import rotation_angle
from components.controller.baseline import BaselineController
from components.flex.sensors import FlexSensors
from components.guidance.ascent import AscentGuidance
from components.rcs.ideal import IdealRCS
from components.vehicle.dynamics import VehicleDynamics

from .backends.inprocess import InProcessSlave
from .master import Master

ROOT = Path(__file__).resolve().parents[1]
FMU_DIR = ROOT / "fmus"
from .wiring import Connection, Wiring

ROLES = ("vehicle", "guidance", "controller", "rcs", "flex")

# role -> (wrapper class, FMU name); the FMU is fmus/<name>.fmu after `python build_fmus.py`
WRAPPERS = {
    "vehicle": ("fmus.vehicle:VehicleFMU", "AresiVehicle"),
    "guidance": ("fmus.guidance:GuidanceFMU", "AresiGuidance"),
    "controller": ("fmus.controller:ControllerFMU", "AresiController"),
    "rcs": ("fmus.rcs:RcsFMU", "AresiRCS"),
    "flex": ("fmus.flex:FlexFMU", "AresiFlex"),
}


def wrapper_class(role: str):
    mod, cls = WRAPPERS[role][0].split(":")
    return getattr(importlib.import_module(mod), cls)


MODEL_CLASSES = {
    "vehicle": VehicleDynamics,
    "guidance": AscentGuidance,
    "controller": BaselineController,
    "rcs": IdealRCS,
    "flex": FlexSensors,
}


def _c(src, sv, dst, dv):
    return Connection(src, sv, dst, dv)


def aresi_wiring() -> Wiring:
    conns = []
    for n in ("r_eci_x", "r_eci_y", "r_eci_z", "v_eci_x", "v_eci_y", "v_eci_z", "q1", "q2", "q3", "q4"):
        conns.append(_c("vehicle", n, "guidance", n))
    for n in ("F_rkt_x", "F_rkt_y", "F_rkt_z", "q1", "q2", "q3", "q4", "p", "q", "r"):
        conns.append(_c("vehicle", n, "flex", n))
    for k in (1, 2, 3, 4):
        conns.append(_c("flex", f"q{k}m", "controller", f"q{k}m"))
        conns.append(_c("guidance", f"q{k}c", "controller", f"q{k}c"))
    for v in ("pm", "qm", "rm"):
        conns.append(_c("flex", v, "controller", v))
    conns += [
        _c("controller", "delta_y_cmd", "vehicle", "delta_y_cmd"),
        _c("controller", "delta_z_cmd", "vehicle", "delta_z_cmd"),
        _c("controller", "T_rcs_cmd", "rcs", "T_rcs_cmd"),
        _c("rcs", "T_rcs", "vehicle", "T_rcs"),
    ]
    return Wiring(conns, held_inputs={("rcs", "T_disturbance"): 0.0})


@dataclass
class Scenario:
    name: str
    description: str
    stop_time: float = 120.0
    step: float = 0.01
    parameters: dict = field(default_factory=dict)  # {instance: {var: value}}
    held: dict = field(default_factory=dict)  # {(instance, input): value} for inputs left unconnected


SCENARIOS = {
    "nominal": Scenario("nominal", "Nominal ascent: flexible vehicle, NMP filters on, ideal RCS, no wind."),
    "rigid": Scenario("rigid", "Rigid vehicle, ideal sensors, no structural filters (chapter 2).",
                      parameters={"flex": {"modes_enabled": 0}, "controller": {"nmp_filters": 0}}),
    "no-nmp-filters": Scenario("no-nmp-filters", "Flexible vehicle without the NMP filters: bending modes 1 "
                               "and 3 go unstable (section 3.4).", parameters={"controller": {"nmp_filters": 0}}),
}

# Design wind: a jet-stream peak of 150 ft/s (about the 95th-percentile scalar wind, 45 m/s) at
# 40,000 ft from the west, built up over a 20,000 ft shear layer, with a 30 ft/s 1-cosine gust at the
# peak (public-facts.md, Winds: NASA-HDBK-1001 shape; the numbers are parameters).
SCENARIOS["wind"] = Scenario(
    "wind", "Nominal vehicle in a design wind: 150 ft/s peak at 40,000 ft from the west, with a 30 ft/s gust.",
    parameters={"vehicle": {"wind_peak_speed": 150.0, "wind_peak_altitude": 40_000.0,
                            "wind_from_azimuth": 4.71238898038469, "gust_speed": 30.0,
                            "gust_center_altitude": 40_000.0}})

# Roll drift (chapter 4): the RCS delivers nothing, so the 47 deg roll maneuver is never flown, and
# the vehicle leaves the pad with a slow uncontrolled roll rate (4.3.1's "uncontrolled, but slow,
# roll motion") that turns it further from the commanded roll. -0.02 rad/s (-1.15 deg/s, growing as
# Ixx falls) makes the roll error pass the 4.11 criterion just after 60 s, as in Figures 4.1-4.3.
ROLL_DRIFT_RATE_RAD_S = -0.02
_ROLL_DRIFT = {"rcs": {"T_max": 0.0}, "vehicle": {"omega0_extra_p": ROLL_DRIFT_RATE_RAD_S}}
_ROLL_HELD: dict = {}
SCENARIOS.update({
    "roll-drift": Scenario("roll-drift", "RCS failed and a slow uncontrolled roll: the baseline pitch/yaw loop "
                           "loses stability slightly after 60 s (Figures 4.1-4.3).", parameters=_ROLL_DRIFT,
                           held=_ROLL_HELD),
    "roll-drift-modified-command": Scenario(
        "roll-drift-modified-command", "Roll drift with the recomputed commanded quaternion (4.22-4.28).",
        parameters={**_ROLL_DRIFT, "controller": {"mode": 1}}, held=_ROLL_HELD),
    "roll-drift-modified-law": Scenario(
        "roll-drift-modified-law", "Roll drift with the modified quaternion feedback law 5.15 (lambda_dot = p).",
        parameters={**_ROLL_DRIFT, "controller": {"mode": 3}}, held=_ROLL_HELD),
    "roll-drift-gain-adjust": Scenario(
        "roll-drift-gain-adjust", "Roll drift with the derivative gain times gamma = 4 and sgn(q4e) (4.30-4.31), on the rigid "
        "vehicle of section 4.5.1 (with 4 Kd the 3.42-3.43 filters no longer stabilise the bending modes).",
        parameters={**_ROLL_DRIFT, "flex": {"modes_enabled": 0}, "controller": {"mode": 2, "gamma": 4.0,
                                                                                  "nmp_filters": 0}},
        held=_ROLL_HELD),
})

# Loss of control: the first time any of these is exceeded (documented in docs/decisions.md).
LOC_ATTITUDE_ERROR_DEG = 30.0  # axis pointing error
LOC_BODY_RATE_DEG_S = 15.0
LOC_BENDING_ROTATION_DEG = 0.5

RECORD = {
    "vehicle": ["r_eci_x", "r_eci_y", "r_eci_z", "v_eci_x", "v_eci_y", "v_eci_z", "q1", "q2", "q3", "q4",
                "p", "q", "r", "alpha", "beta", "mach", "qbar", "v_rel", "altitude", "thrust", "delta_y",
                "delta_z", "mass", "cg_x", "x_cg", "x_cp", "Ixx", "Iyy", "Izz", "C_N_alpha", "pos_pad_up",
                "pos_pad_east", "pos_pad_north", "T_rcs"],
    "guidance": ["q1c", "q2c", "q3c", "q4c", "phase", "launch_azimuth", "roll_maneuver"],
    "controller": ["delta_y_cmd", "delta_z_cmd", "T_rcs_cmd", "q1e", "q2e", "q3e", "q4e"],
    "rcs": ["T_rcs"],
    "flex": ["q1m", "q2m", "q3m", "q4m", "pm", "qm", "rm", "theta_b_x", "theta_b_y", "theta_b_z"]
    + [f"eta_{i}" for i in range(1, 7)],
}


@dataclass
class Results:
    scenario: str
    time: np.ndarray
    columns: dict  # "instance.variable" -> array
    wall_time_s: float
    step: float

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    def at(self, key: str, t: float) -> float:
        """The signal interpolated at t; NaN outside the run (never a clamped end value)."""
        if len(self.time) == 0 or not (self.time[0] - 1e-9 <= t <= self.time[-1] + 1e-9):
            return float("nan")
        return float(np.interp(t, self.time, self.columns[key]))


def scenario_parameters(scenario: Scenario, overrides: dict | None = None) -> dict:
    params = {k: dict(v) for k, v in scenario.parameters.items()}
    for inst, vals in (overrides or {}).items():
        params.setdefault(inst, {}).update(vals)
    unknown = set(params) - set(ROLES)
    if unknown:
        raise ValueError(f"unknown instance(s) {sorted(unknown)}: the roles are {list(ROLES)}")
    return params


def make_slaves(backend: str = "inprocess", fmu_dir: Path | None = None, swaps: dict | None = None) -> dict:
    """One slave per role: the wrapper class in-process, or the built FMU through fmpy.
    swaps: role -> path of another FMU to use in that role."""
    from .backends.fmu import FmuSlave
    if backend not in ("inprocess", "fmu"):
        raise ValueError(f"unknown backend {backend!r}: use 'inprocess' or 'fmu'")
    swaps = swaps or {}
    slaves = {}
    try:
        for role in ROLES:
            if role in swaps:
                slaves[role] = FmuSlave(swaps[role], role)
            elif backend == "inprocess":
                slaves[role] = InProcessSlave(wrapper_class(role), role)
            else:
                path = Path(fmu_dir or FMU_DIR) / f"{WRAPPERS[role][1]}.fmu"
                if not path.is_file():
                    raise FileNotFoundError(f"{path}: FMU not built; run `python build_fmus.py` first")
                slaves[role] = FmuSlave(path, role)
    except Exception:
        for s in slaves.values():
            s.close()
        raise
    return slaves


def run(name: str = "nominal", overrides: dict | None = None, stop_time: float | None = None,
        step: float | None = None, algorithm: str = "jacobi", backend: str = "inprocess",
        fmu_dir: Path | None = None, swaps: dict | None = None, data=None, record: dict | None = None,
        sink=None, progress=None) -> Results:
    """Run a scenario and return its recorded signals.

    sink: an object with header(names) and row(t, values), given every communication point as it
    is reached (results/CsvSink streams them to disk). progress: callable(t, t_stop) or None.
    If the run fails, the exception carries the partial Results as `exc.partial_results`.
    """
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}")
    sc = SCENARIOS[name]
    params = scenario_parameters(sc, overrides)
    slaves = make_slaves(backend, fmu_dir, swaps)
    try:
        if data is not None:
            slaves["vehicle"].model.data = data
        for role, vals in params.items():
            slaves[role].set_parameters(vals)
        wiring = aresi_wiring()
        wiring.held_inputs.update(sc.held)
        master = Master(slaves, wiring, algorithm)
        rec = record or RECORD
        keys = [(inst, v) for inst, vs in rec.items() for v in vs]
        getters = [(slaves[inst], list(vs)) for inst, vs in rec.items()]
        rows: list = []
        times: list = []
        h = step or sc.step
        t_stop = stop_time or sc.stop_time
        if sink is not None:
            sink.header([f"{i}.{v}" for i, v in keys])

        def observe(t, _m):
            row = []
            for s, names in getters:
                row.extend(s.get(names))
            times.append(t)
            rows.append(row)
            if sink is not None:
                sink.row(t, row)
            if progress is not None:
                progress(t, t_stop)

        t0 = time.perf_counter()
        try:
            master.run(0.0, t_stop, h, observe)
        except BaseException as exc:
            exc.partial_results = _results(name, keys, times, rows, time.perf_counter() - t0, h, backend)
            raise
        wall = time.perf_counter() - t0
    finally:
        for s in slaves.values():
            s.close()
    return _results(name, keys, times, rows, wall, h, backend)


def _results(name, keys, times, rows, wall, h, backend) -> Results:
    arr = np.array(rows, dtype=float).reshape(len(rows), len(keys))
    cols = {f"{i}.{v}": arr[:, k] for k, (i, v) in enumerate(keys)}
    res = Results(name, np.array(times), cols, wall, h)
    res.backend = backend
    return res


def run_inprocess(name: str = "nominal", **kw) -> Results:
    return run(name, backend="inprocess", **kw)


def loss_of_control(res: Results) -> float | None:
    """Time (s) of the first loss-of-control sign, or None: the body axis more than 30 deg from the
    commanded axis, a body rate above 15 deg/s, or a bending rotation at the IU above 0.5 deg. The
    roll error alone is not a loss of control (it grows by design in the roll-drift scenarios)."""
    q2e, q3e = res["controller.q2e"], res["controller.q3e"]
    # angle between body x and commanded x: cos = C(q_e)[0, 0] = 1 - 2 (q2e^2 + q3e^2)
    err = np.degrees(np.arccos(np.clip(1.0 - 2.0 * (q2e**2 + q3e**2), -1.0, 1.0)))
    rate = np.degrees(np.sqrt(sum(res[f"vehicle.{n}"] ** 2 for n in "pqr")))
    bend = np.degrees(np.sqrt(sum(res[f"flex.theta_b_{a}"] ** 2 for a in "xyz")))
    bad = (err > LOC_ATTITUDE_ERROR_DEG) | (rate > LOC_BODY_RATE_DEG_S) | (bend > LOC_BENDING_ROTATION_DEG)
    idx = np.flatnonzero(bad)
    return float(res.time[idx[0]]) if idx.size else None


def _max_abs_deg(x) -> float:
    return math.degrees(float(np.max(np.abs(x)))) if len(x) else float("nan")


def nominal_outcomes(res: Results) -> dict:
    """The envelope numbers of the nominal ascent that issue 2 and chapter 2 quote."""
    t = res.time
    qbar = res["vehicle.qbar"]
    i_max = int(np.argmax(qbar))
    gt = t >= 30.0
    qe = np.column_stack([res[f"controller.q{k}e"] for k in (1, 2, 3, 4)])
    err = np.array([rotation_angle(x) for x in qe])
    norms = np.sqrt(sum(res[f"vehicle.q{k}"] ** 2 for k in (1, 2, 3, 4)))
    return {
        "max_qbar_psf": float(qbar[i_max]),
        "t_max_qbar_s": float(t[i_max]),
        "mach_120s": res.at("vehicle.mach", 120.0) if t[-1] >= 120.0 else float("nan"),
        "altitude_120s_ft": res.at("vehicle.altitude", 120.0) if t[-1] >= 120.0 else float("nan"),
        "v_rel_60s_ftps": res.at("vehicle.v_rel", 60.0),
        "altitude_60s_ft": res.at("vehicle.altitude", 60.0),
        "mach_60s": res.at("vehicle.mach", 60.0),
        "qbar_60s_psf": res.at("vehicle.qbar", 60.0),
        "mass_60s_slug": res.at("vehicle.mass", 60.0),
        "thrust_60s_lbf": res.at("vehicle.thrust", 60.0),
        "x_cg_60s_ft": res.at("vehicle.x_cg", 60.0),
        "x_cp_60s_ft": res.at("vehicle.x_cp", 60.0),
        "launch_azimuth_deg": math.degrees(res["guidance.launch_azimuth"][-1]),
        "roll_maneuver_deg": math.degrees(res["guidance.roll_maneuver"][-1]),
        "max_abs_alpha_gt_deg": _max_abs_deg(res["vehicle.alpha"][gt]),
        "max_abs_beta_gt_deg": _max_abs_deg(res["vehicle.beta"][gt]),
        "max_abs_gimbal_deg": math.degrees(float(max(np.max(np.abs(res["vehicle.delta_y"])),
                                                     np.max(np.abs(res["vehicle.delta_z"]))))),
        "max_attitude_error_deg": math.degrees(float(err.max())),
        "max_quat_norm_error": float(np.max(np.abs(norms - 1.0))),
        "t_loss_of_control_s": loss_of_control(res),
        "max_bending_rotation_deg": float(np.degrees(np.max(np.sqrt(sum(res[f"flex.theta_b_{a}"] ** 2
                                                                         for a in "xyz"))))),
        "wall_time_s": res.wall_time_s,
    }
