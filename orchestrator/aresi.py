"""The Ares-I system: its five roles, their wiring, scenarios, and a run through the master.

The instance names are the role names. The controller reads the flex/sensor
role's measurements, never the vehicle's truth; with `flex.modes_enabled = 0`
those are the truth (ideal sensors, the rigid vehicle).
"""

from __future__ import annotations

import importlib
import math
import tomllib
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
from .master import Event
from .system import Results, System
from .units import conversion
from .wiring import Connection, Wiring, WiringError

ROOT = Path(__file__).resolve().parents[1]


class ScenarioError(ValueError):
    """A malformed scenario file or an unknown scenario; the message names the file and key."""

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


# Connections made only when both ends have the variables: a replacement controller without air
# data still fills the role (role_requirements does not ask for them).
OPTIONAL_CONNECTIONS = (("vehicle", "alpha", "controller", "alpha_m"), ("vehicle", "beta", "controller", "beta_m"),
                        ("vehicle", "v_rel", "controller", "v_rel_m"))


def aresi_wiring_for(has) -> Wiring:
    """The wiring with the optional connections whose ends exist; has(instance, variable) -> bool."""
    w = aresi_wiring()
    w.connections += [_c(*c) for c in OPTIONAL_CONNECTIONS if has(c[0], c[1]) and has(c[2], c[3])]
    return w


@dataclass
class Scenario:
    name: str
    description: str
    stop_time: float = 120.0
    step: float = 0.01
    parameters: dict = field(default_factory=dict)  # {instance: {var: value}}
    held: dict = field(default_factory=dict)  # {(instance, input): value} for inputs left unconnected
    components: dict = field(default_factory=dict)  # {role: FMU name (fmus/<name>.fmu) or path}
    events: list = field(default_factory=list)  # [Event]
    record: dict | None = None  # {instance: [variables]}; None: RECORD
    rates: dict = field(default_factory=dict)  # {role: m}: step the role every m base steps
    file: Path | None = None


SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
_SCENARIO_KEYS = {"description", "stop_time", "step", "parameters", "held", "components", "events", "record",
                  "rates"}


def _number(x, where: str, error=ScenarioError) -> float:
    """A finite number read from a TOML file; `error` names the file and key otherwise."""
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise error(f"{where}: {x!r} is not a finite number")
    return float(x)


def read_toml(path: Path, error, what: str) -> dict:
    """A TOML file as a dict; any failure is `error` naming the file (scenarios, dispersion specs)."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise error(f"{path}: {what} not found") from None
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise error(f"{path}: malformed TOML ({exc})") from None


def load_scenario(path) -> Scenario:
    """A scenario from a TOML file; ScenarioError names the file and the key at fault."""
    path = Path(path)
    d = read_toml(path, ScenarioError, "scenario file")
    unknown = set(d) - _SCENARIO_KEYS
    if unknown:
        raise ScenarioError(f"{path}: unknown key(s) {sorted(unknown)}; known: {sorted(_SCENARIO_KEYS)}")
    where = str(path)
    sc = Scenario(path.stem, str(d.get("description", "")), file=path)
    if "stop_time" in d:
        sc.stop_time = _number(d["stop_time"], f"{where}: stop_time")
    if "step" in d:
        sc.step = _number(d["step"], f"{where}: step")
        if sc.step <= 0:
            raise ScenarioError(f"{where}: step must be positive, got {sc.step}")
    for key in ("parameters", "components", "held", "record", "rates"):
        if key in d and not isinstance(d[key], dict):
            raise ScenarioError(f"{where}: [{key}] must be a table")
    for inst, vals in d.get("parameters", {}).items():
        if inst not in ROLES:
            raise ScenarioError(f"{where}: [parameters.{inst}]: unknown instance; the roles are {list(ROLES)}")
        if not isinstance(vals, dict):
            raise ScenarioError(f"{where}: [parameters.{inst}] must be a table of VARIABLE = VALUE")
        sc.parameters[inst] = {k: _number(v, f"{where}: parameters.{inst}.{k}") for k, v in vals.items()}
    for role, comp in d.get("components", {}).items():
        if role not in ROLES:
            raise ScenarioError(f"{where}: [components] {role!r}: unknown role; the roles are {list(ROLES)}")
        if not isinstance(comp, str):
            raise ScenarioError(f"{where}: components.{role} must be an FMU name or path")
        sc.components[role] = comp
    for key, v in d.get("held", {}).items():
        inst, _, var = key.partition(".")
        if inst not in ROLES or not var:
            raise ScenarioError(f"{where}: held {key!r}: expected ROLE.INPUT with a role of {list(ROLES)}")
        sc.held[(inst, var)] = _number(v, f"{where}: held.{key}")
    events = d.get("events", [])
    if not isinstance(events, list):
        raise ScenarioError(f"{where}: events must be an array of tables ([[events]])")
    for k, e in enumerate(events):
        w = f"{where}: events[{k}]"
        if not isinstance(e, dict) or set(e) - {"time", "set", "value", "note"} or not {"time", "set", "value"} <= set(e):
            raise ScenarioError(f"{w}: expected time = T, set = \"INSTANCE.VARIABLE\", value = V")
        inst, _, var = str(e["set"]).partition(".")
        if inst not in ROLES or not var:
            raise ScenarioError(f"{w}: set {e['set']!r}: expected ROLE.VARIABLE with a role of {list(ROLES)}")
        t = _number(e["time"], f"{w}.time")
        if not 0.0 <= t <= sc.stop_time:
            raise ScenarioError(f"{w}: time {t:g} s is outside the run (0 to {sc.stop_time:g} s)")
        sc.events.append(Event(t, inst, var, _number(e["value"], f"{w}.value")))
    for role, m in d.get("rates", {}).items():
        if role not in ROLES:
            raise ScenarioError(f"{where}: [rates] {role!r}: unknown role; the roles are {list(ROLES)}")
        if isinstance(m, bool) or not isinstance(m, int) or m < 1:
            raise ScenarioError(f"{where}: rates.{role} = {m!r}: a whole number of base steps >= 1")
        sc.rates[role] = m
    if "record" in d:
        rec = {}
        for inst, names in d["record"].items():
            if inst not in ROLES or not isinstance(names, list) or not all(isinstance(n, str) for n in names):
                raise ScenarioError(f"{where}: record.{inst}: expected a role and a list of variable names")
            rec[inst] = names
        sc.record = rec
    return sc


def _load_shipped() -> dict:
    out = {}
    for p in sorted(SCENARIO_DIR.glob("*.toml")):
        out[p.stem] = load_scenario(p)
    # the order users read them in: the nominal case first
    return dict(sorted(out.items(), key=lambda kv: (kv[0] != "nominal", kv[0])))


SCENARIOS = _load_shipped()


def get_scenario(name_or_path) -> Scenario:
    """A shipped scenario by name, or a TOML file by path."""
    if isinstance(name_or_path, Scenario):
        return name_or_path
    s = str(name_or_path)
    if s in SCENARIOS:
        return SCENARIOS[s]
    if s.endswith(".toml"):
        return load_scenario(s)
    raise ScenarioError(f"unknown scenario {s!r}; known: {', '.join(SCENARIOS)} (or a path to a .toml file)")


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


def scenario_parameters(scenario: Scenario, overrides: dict | None = None) -> dict:
    params = {k: dict(v) for k, v in scenario.parameters.items()}
    for inst, vals in (overrides or {}).items():
        params.setdefault(inst, {}).update(vals)
    unknown = set(params) - set(ROLES)
    if unknown:
        raise ValueError(f"unknown instance(s) {sorted(unknown)}: the roles are {list(ROLES)}")
    for inst, vals in params.items():
        for k, v in vals.items():
            if not math.isfinite(float(v)):
                raise ValueError(f"{inst}.{k} = {v}: not a finite number")
    return params


def role_requirements(role: str) -> dict:
    """The variables the Ares-I system needs of a role: {name: (causality, unit)}, from the
    connections and held inputs of the wiring and the role's declared interface."""
    itf = MODEL_CLASSES[role].interface
    w = aresi_wiring()
    names = {c.src_var for c in w.connections if c.src == role} | {c.dst_var for c in w.connections if c.dst == role}
    names |= {v for (i, v) in w.held_inputs if i == role}
    return {n: (itf.by_name[n].causality, itf.by_name[n].unit) for n in sorted(names)}


def check_role(slave, role: str) -> None:
    """Refuse a replacement FMU that cannot fill the role; one message names every mismatch."""
    from components.common.units import si_signature

    from .units import UnitDef
    problems = []
    for name, (caus, unit) in role_requirements(role).items():
        if name not in slave.vr:
            problems.append(f"no variable {name!r} ({caus}, {unit})")
            continue
        have = slave.causality.get(name)
        if have != caus:
            problems.append(f"{name!r} is {have}, the role needs {caus}")
            continue
        u = slave.units.get(name)
        want = UnitDef(unit, *si_signature(unit))
        got = (slave.unit_defs or {}).get(u) if u else None
        if u and got is None:
            got = UnitDef(u, None)
        try:
            conversion(got, want, name)
        except WiringError:
            problems.append(f"{name!r} has unit {u!r}, the role needs {unit!r}")
    if problems:
        raise WiringError(f"{getattr(slave, 'path', slave.name)} cannot be the {role}: " + "; ".join(problems))


def _component_source(role: str, comp: str | None, backend: str, fmu_dir: Path | None):
    """('fmu', path) or ('class', wrapper class) for a role's component name or path."""
    from .fmu_build import default_specs
    if comp is None:
        comp = WRAPPERS[role][1]
    if comp.endswith(".fmu"):
        return "fmu", Path(comp)
    specs = {s.name or s.wrapper_class().fmu_name: s for s in default_specs()}
    if comp not in specs:
        raise ScenarioError(f"{role}: unknown component {comp!r}; built ones: {', '.join(specs)} (or a path to "
                            "an .fmu)")
    if backend == "fmu":
        from .fmu_build import default_fmu_dir
        path = Path(fmu_dir or default_fmu_dir()) / f"{comp}.fmu"
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no such FMU")
        return "fmu", path
    spec = specs[comp]
    cls = spec.wrapper_class()
    if spec.defaults:
        cls = type(comp, (cls,), {"parameter_defaults": {**cls.parameter_defaults, **spec.defaults}})
    return "class", cls


def make_slaves(backend: str = "inprocess", fmu_dir: Path | None = None, swaps: dict | None = None,
                components: dict | None = None, build_missing: bool = True) -> dict:
    """One slave per role: the wrapper class in-process, or the built FMU through fmpy.
    components: role -> FMU name or path chosen by the scenario; swaps: role -> path of another FMU
    (the CLI's --set), always run through fmpy and checked against the role. build_missing: build
    the FMUs needed that are missing or from other sources first (fmu_build.fmus_ready)."""
    from .backends.fmu import FmuSlave
    if backend not in ("inprocess", "fmu"):
        raise ValueError(f"unknown backend {backend!r}: use 'inprocess' or 'fmu'")
    swaps = swaps or {}
    bad = set(swaps) - set(ROLES)
    if bad:
        raise ScenarioError(f"--set {sorted(bad)[0]}=...: unknown role; the roles are {list(ROLES)}")
    for role, path in swaps.items():  # the FMUs the user named first: before anything is built
        if not Path(path).is_file():
            raise FileNotFoundError(f"--set {role}={path}: no such FMU file")
    if backend == "fmu" and build_missing:
        from .fmu_build import fmus_ready
        names = {(components or {}).get(r) or WRAPPERS[r][1] for r in ROLES if r not in swaps}
        fmu_dir = fmus_ready(fmu_dir, {n for n in names if not n.endswith(".fmu")})
    slaves = {}
    try:
        # the FMUs the user named first: a mistake in them is reported before a missing build
        for role in sorted(ROLES, key=lambda r: r not in swaps):
            if role in swaps:
                kind, src = "fmu", Path(swaps[role])
            else:
                kind, src = _component_source(role, (components or {}).get(role), backend, fmu_dir)
            if kind == "fmu":
                slaves[role] = FmuSlave(src, role)
                check_role(slaves[role], role)
            else:
                slaves[role] = InProcessSlave(src, role)
    except BaseException:
        for s in slaves.values():
            s.close()
        raise
    return {role: slaves[role] for role in ROLES}


def run(name="nominal", overrides: dict | None = None, stop_time: float | None = None,
        step: float | None = None, algorithm: str = "jacobi", backend: str = "inprocess",
        fmu_dir: Path | None = None, swaps: dict | None = None, data=None, record: dict | None = None,
        sink=None, progress=None, rates: dict | None = None, keep: bool = True,
        step_timeout: float | None = None, build_missing: bool = True) -> Results:
    """Run a scenario (a shipped name, a TOML path, or a Scenario) and return its recorded signals.

    sink: an object with header(names) and row(t, values), given every communication point as it
    is reached (results/CsvSink streams them to disk). progress: callable(t, t_stop) or None.
    rates: {role: m} to step a role every m base steps. keep=False keeps only the last point in
    memory (stream the rest to a sink). If the run fails, the exception carries the partial Results
    as `exc.partial_results`.
    """
    sc = get_scenario(name)
    params = scenario_parameters(sc, overrides)
    slaves = make_slaves(backend, fmu_dir, swaps, sc.components, build_missing)
    system = System(slaves, aresi_wiring_for(lambda i, v: v in slaves[i].vr), name=sc.name,
                    rates={**sc.rates, **(rates or {})})
    try:
        if data is not None:
            slaves["vehicle"].model.data = data
        for role, vals in params.items():
            slaves[role].set_parameters(vals)
        system.wiring.held_inputs.update(sc.held)
        rec = record or sc.record or RECORD
        # a replacement may lack a diagnostic the Ares-I parts have; record what it has
        rec = {i: [v for v in vs if v in slaves[i].vr] for i, vs in rec.items()}
        res = system.simulate(stop_time or sc.stop_time, step or sc.step, algorithm, record=rec,
                              events=sc.events, sink=sink, progress=progress, label=sc.name, keep=keep,
                              step_timeout=step_timeout)
    finally:
        system.close()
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


def trajectory_distance(a: Results, b: Results) -> np.ndarray:
    """Distance between the vehicle positions of two runs at each recorded point (ft)."""
    return np.sqrt(sum((a[f"vehicle.r_eci_{x}"] - b[f"vehicle.r_eci_{x}"]) ** 2 for x in "xyz"))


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


def export_ssp(path, fmu_dir: Path | None = None, scenario="nominal") -> Path:
    """Write the Ares-I system as an SSP archive: the role FMUs of a scenario (not its events), the
    wiring, the scenario's parameters and held inputs as per-component .ssv bindings, and its stop
    time and step as the DefaultExperiment (with the OSP step annotation libcosim reads)."""
    from .ssp import write_ssp
    sc = get_scenario(scenario)
    params = scenario_parameters(sc)
    from fmpy import read_model_description
    sources = {role: _component_source(role, sc.components.get(role), "fmu", fmu_dir)[1] for role in ROLES}
    names = {role: {v.name for v in read_model_description(str(src)).modelVariables} for role, src in sources.items()}
    wiring = aresi_wiring_for(lambda i, v: v in names[i])
    wiring.held_inputs.update(sc.held)
    comps = []
    for role in ROLES:
        src = sources[role]
        vals = dict(params.get(role, {}))
        vals.update({v: x for (i, v), x in wiring.held_inputs.items() if i == role})
        # integers stay integers in the .ssv (an FMI Integer parameter refuses a Real)
        types = {v.name: v.type for v in read_model_description(str(src)).modelVariables}
        vals = {k: (int(v) if types.get(k) == "Integer" else float(v)) for k, v in vals.items()}
        comps.append((role, src, vals))
    return write_ssp(path, "AresI", comps, wiring.connections, 0.0, sc.stop_time, sc.step)
