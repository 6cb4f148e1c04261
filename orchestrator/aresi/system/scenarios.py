"""Scenarios: TOML files of parameters, held inputs, components, events, recorded signals and
rates (the shipped ones in scenarios/), read with every key checked."""

from __future__ import annotations

import functools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ...cosim.master import Event
from .catalogue import NOMINAL_STEP_S, NOMINAL_STOP_S, ROLES
from .names import is_path
from ...cosim.errors import InvalidInput, did_you_mean


class ScenarioError(InvalidInput):
    """A malformed scenario file or an unknown scenario; the message names the file and key."""


@dataclass
class Scenario:
    """A run of the Ares-I system as a shipped TOML file or your own gives it: its stop time and step
    (s), parameter values per instance, inputs held unconnected, components swapped in, timed events,
    what to record and the roles' step rates. get_scenario("nominal") reads a shipped one;
    `aresi scenarios` lists them."""

    name: str
    description: str
    stop_time: float = NOMINAL_STOP_S
    step: float = NOMINAL_STEP_S
    parameters: dict = field(default_factory=dict)  # {instance: {var: value}}
    held: dict = field(default_factory=dict)  # {(instance, input): value} for inputs left unconnected
    components: dict = field(default_factory=dict)  # {role: FMU name (fmus/<name>.fmu) or path}
    events: list = field(default_factory=list)  # [Event]
    record: dict | None = None  # {instance: [variables]}; None: RECORD
    rates: dict = field(default_factory=dict)  # {role: m}: step the role every m base steps
    file: Path | None = None

    @property
    def origin(self) -> str:
        """How messages name the scenario: its file, or its name."""
        return str(self.file) if self.file else f"scenario {self.name!r}"


SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
_SCENARIO_KEYS = {"description", "stop_time", "step", "parameters", "held", "components", "events", "record",
                  "rates"}


def number(x, where: str, error=ScenarioError) -> float:
    """A finite number read from a TOML file; `error` names the file and key otherwise."""
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise error(f"{where}: {x!r} is not a finite number")
    return float(x)


def setting(x, where: str, error=ScenarioError):
    """A value for a variable read from a TOML file, kept as written (a boolean stays a boolean and
    an integer an integer, a number with its unit, {value = 270, unit = "deg"}, a table of the two):
    whether it suits its variable is decided where it is set (cosim.values)."""
    if isinstance(x, bool):
        return x
    if isinstance(x, dict):
        if set(x) != {"value", "unit"} or not isinstance(x["unit"], str):
            raise error(f"{where}: a value with a unit is {{value = NUMBER, unit = \"NAME\"}}, not {x!r}")
        return {"value": number(x["value"], f"{where}.value", error), "unit": x["unit"]}
    return int(x) if isinstance(x, int) else number(x, where, error)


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
        sc.stop_time = number(d["stop_time"], f"{where}: stop_time")
    if "step" in d:
        sc.step = number(d["step"], f"{where}: step")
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
        sc.parameters[inst] = {k: setting(v, f"{where}: parameters.{inst}.{k}") for k, v in vals.items()}
    for role, comp in d.get("components", {}).items():
        if role not in ROLES:
            raise ScenarioError(f"{where}: [components] {role!r}: unknown role; the roles are {list(ROLES)}")
        if not isinstance(comp, str):
            raise ScenarioError(f"{where}: components.{role} must be an FMU name or path")
        if is_path(comp) and not Path(comp).is_absolute():
            # a path in a scenario file is the file's own: the same FMU flies from whatever folder
            # the run is started in
            comp = str(path.resolve().parent / comp)
        sc.components[role] = comp
    for key, v in d.get("held", {}).items():
        inst, _, var = key.partition(".")
        if inst not in ROLES or not var:
            raise ScenarioError(f"{where}: held {key!r}: expected ROLE.INPUT with a role of {list(ROLES)}")
        sc.held[(inst, var)] = setting(v, f"{where}: held.{key}")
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
        t = number(e["time"], f"{w}.time")
        if not 0.0 <= t <= sc.stop_time:
            raise ScenarioError(f"{w}: time {t:g} s is outside the run (0 to {sc.stop_time:g} s)")
        sc.events.append(Event(t, inst, var, setting(e["value"], f"{w}.value"), where=f"{w} (set {e['set']})"))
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


@functools.lru_cache(maxsize=1)
def shipped() -> dict:
    """The shipped scenarios by name, read on first use."""
    return _load_shipped()


def get_scenario(name_or_path) -> Scenario:
    """A shipped scenario by name, or a TOML file by path."""
    if isinstance(name_or_path, Scenario):
        return name_or_path
    s = str(name_or_path)
    if s in shipped():
        return shipped()[s]
    if s.endswith(".toml"):
        return load_scenario(s)
    raise ScenarioError(f"unknown scenario {s!r}{did_you_mean(s, shipped())}; known: {', '.join(shipped())} (or a "
                        "path to a .toml file)")
