"""The dispersion specification (TOML) and the draw of run i's parameters from (seed, i) alone.

    scenario = "nominal"           # a shipped scenario or a .toml path
    stop_time = 120.0              # s, optional
    keep = ["max_q_alpha_psf_deg"] # summary outputs to keep (default: all numeric ones)
    timeseries = false             # also persist each run's results.csv

    [[dispersion]]
    set = "vehicle.inertia_scale"  # ROLE.PARAMETER
    dist = "uniform"               # uniform: low, high | normal: mean, std, optional low/high (truncated)
    low = 0.95
    high = 1.05
    offset = false                 # true: the draw is added to the parameter's nominal value
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...cosim.errors import InvalidInput


class SpecError(InvalidInput):
    """A malformed dispersion spec; the message names the file and the entry."""


SPEC_DIR = Path(__file__).with_name("specs")


def shipped_specs() -> dict:
    """The shipped dispersion specs by name (table34: Table 3.4)."""
    return {p.stem: p for p in sorted(SPEC_DIR.glob("*.toml"))}


def spec_file(text) -> Path:
    """The spec a user names: a shipped one by its name, a .toml file by its path (names.is_path)."""
    from ...cosim.errors import did_you_mean
    from ..system.names import is_path

    if is_path(text, ".toml"):
        return Path(text)
    text = str(text)
    known = shipped_specs()
    if text not in known:
        raise SpecError(f"{text!r}: no shipped dispersion spec of that name{did_you_mean(text, known)}; shipped: "
                        f"{', '.join(known)}, or give a path to a .toml file")
    return known[text]


@dataclass(frozen=True)
class Dispersion:
    instance: str
    variable: str
    dist: str
    a: float  # uniform: low; normal: mean
    b: float  # uniform: high; normal: std
    low: float = -math.inf  # truncation of a normal
    high: float = math.inf
    offset: bool = False

    @property
    def target(self) -> str:
        return f"{self.instance}.{self.variable}"


@dataclass
class Spec:
    scenario: str
    dispersions: list
    stop_time: float | None = None
    keep: list | None = None
    timeseries: bool = False
    text: str = ""
    file: Path | None = None
    nominal: dict = field(default_factory=dict)  # target -> nominal value, for offsets
    scenario_text: str = ""  # everything the resolved scenario holds (its repr), for the resume check

    @property
    def digest(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()[:16]

    @property
    def scenario_digest(self) -> str:
        """What the runs fly besides the spec: a campaign resumes only while this is unchanged."""
        return hashlib.sha256(self.scenario_text.encode()).hexdigest()[:16]

    def draw(self, seed: int, index: int) -> dict:
        """{instance: {variable: value}} of run `index`: a function of (seed, index) only."""
        rng = np.random.default_rng(np.random.SeedSequence([int(seed), int(index)]))
        out: dict = {}
        for d in self.dispersions:
            if d.dist == "uniform":
                x = float(rng.uniform(d.a, d.b))
            else:  # truncated normal by inverse CDF (scipy): one uniform per dispersion, so the stream is fixed
                from scipy.stats import truncnorm
                x = float(truncnorm.ppf(rng.uniform(), (d.low - d.a) / d.b, (d.high - d.a) / d.b, loc=d.a, scale=d.b))
            if d.offset:
                x += self.nominal[d.target]
            out.setdefault(d.instance, {})[d.variable] = x
        return out


def _num(x, where):
    from ..system.scenarios import number
    return number(x, where, SpecError)


def _flag(e: dict, key: str, where: str) -> bool:
    """A TOML boolean: the string "false" is true to Python, so only true and false are taken."""
    v = e.get(key, False)
    if not isinstance(v, bool):
        raise SpecError(f"{where}.{key} = {v!r}: expected true or false")
    return v


def _connected_inputs() -> set:
    from ..system.roles import aresi_wiring_for
    return {(c.dst, c.dst_var) for c in aresi_wiring_for(lambda i, v: True).connections}


def _check_target(disp: Dispersion, var, where: str, base: float = 0.0) -> None:
    """A draw is a real number anywhere in its distribution's support: the target must be a Real
    that the start route may set, and the values the runs set (the draw, or the nominal value plus
    the draw for an offset) must lie within its declared min and max, so that no run is refused for
    its draw. base: the nominal value an offset is added to."""
    if var is None:
        return  # a swapped component's parameter: checked by the FMU's own declaration at run time
    if var.causality not in ("parameter", "input"):
        raise SpecError(f"{where}: {disp.target} is an {var.causality}, not a parameter; it cannot be dispersed")
    if var.type != "Real":
        raise SpecError(f"{where}: {disp.target} is an {var.type}; a {disp.dist} draw gives real numbers, so "
                        "only Real parameters can be dispersed")
    lo, hi = (disp.a, disp.b) if disp.dist == "uniform" else (disp.low, disp.high)
    lo, hi = lo + base, hi + base  # an offset is added to the nominal value: the run sets the sum
    if var.min is not None and lo < var.min:
        raise SpecError(f"{where}: draws as low as {lo:g}{_sum(disp, base)} go below {disp.target}'s declared "
                        f"minimum {var.min:g}" + (" (truncate the normal with low)" if disp.dist == "normal" else ""))
    if var.max is not None and hi > var.max:
        raise SpecError(f"{where}: draws as high as {hi:g}{_sum(disp, base)} go above {disp.target}'s declared "
                        f"maximum {var.max:g}" + (" (truncate the normal with high)" if disp.dist == "normal" else ""))


def _sum(disp: Dispersion, base: float) -> str:
    return f" (the nominal {base:g} plus the offset)" if disp.offset else ""


def load_spec(path) -> Spec:
    from ..system.catalogue import MODEL_CLASSES, ROLES
    from ..system.scenarios import get_scenario, read_toml

    path = spec_file(path)
    d = read_toml(path, SpecError, "dispersion spec")
    text = path.read_text()
    known = {"scenario", "stop_time", "keep", "timeseries", "dispersion"}
    if set(d) - known:
        raise SpecError(f"{path}: unknown key(s) {sorted(set(d) - known)}; known: {sorted(known)}")
    try:
        sc = get_scenario(d.get("scenario", "nominal"))
    except ValueError as exc:
        raise SpecError(f"{path}: scenario: {exc}") from None
    spec = Spec(sc.name if sc.file is None or sc.file.parent.name == "scenarios" else str(sc.file), [],
                text=text, file=path, scenario_text=repr(sc))
    if "stop_time" in d:
        spec.stop_time = _num(d["stop_time"], f"{path}: stop_time")
        if spec.stop_time <= 0:
            raise SpecError(f"{path}: stop_time must be positive")
        if spec.stop_time < sc.step:  # every run would fail at its set-up
            raise SpecError(f"{path}: stop_time {spec.stop_time:g} s is shorter than one step of the scenario "
                            f"({sc.step:g} s)")
    if "keep" in d:
        from ..runs.results import SUMMARY_UNITS
        known_out = sorted({*SUMMARY_UNITS, "loss_of_control"})
        if not isinstance(d["keep"], list) or not all(isinstance(k, str) for k in d["keep"]):
            raise SpecError(f"{path}: keep must be a list of summary output names")
        for k in d["keep"]:
            if k not in known_out:
                from ...cosim.errors import did_you_mean
                raise SpecError(f"{path}: keep: {k!r} is not a summary output{did_you_mean(k, known_out)}; "
                                f"known: {', '.join(known_out)}")
        spec.keep = d["keep"]
    spec.timeseries = _flag(d, "timeseries", str(path))
    seen = set()
    if not isinstance(d.get("dispersion", []), list):
        raise SpecError(f"{path}: dispersion must be an array of tables ([[dispersion]])")
    for k, e in enumerate(d.get("dispersion", [])):
        w = f"{path}: dispersion[{k}]"
        if not isinstance(e, dict) or "set" not in e or "dist" not in e:
            raise SpecError(f"{w}: needs set = \"ROLE.PARAMETER\" and dist = \"uniform\" or \"normal\"")
        if not isinstance(e["set"], str):
            raise SpecError(f"{w}: set {e['set']!r}: expected \"ROLE.PARAMETER\"")
        inst, _, var = e["set"].partition(".")
        if inst not in ROLES or not var:
            raise SpecError(f"{w}: set {e['set']!r}: expected ROLE.PARAMETER with a role of {list(ROLES)}")
        itf = MODEL_CLASSES[inst].interface.by_name
        if var not in itf or itf[var].causality not in ("parameter", "input"):
            if not (inst == "rcs" and sc.components.get("rcs")):  # a swapped RCS has its own parameters
                raise SpecError(f"{w}: {inst} has no parameter {var!r}")
        if e["set"] in seen:
            raise SpecError(f"{w}: {e['set']} is dispersed twice")
        seen.add(e["set"])
        extra = set(e) - {"set", "dist", "low", "high", "mean", "std", "offset", "note"}
        if extra:
            raise SpecError(f"{w}: unknown key(s) {sorted(extra)}")
        if not isinstance(e["dist"], str):
            raise SpecError(f"{w}: dist {e['dist']!r}: use 'uniform' or 'normal'")
        offset = _flag(e, "offset", w)
        need = {"uniform": ("low", "high"), "normal": ("std",)}.get(e["dist"], ())
        missing = [k for k in need if k not in e]
        if missing:
            raise SpecError(f"{w}: a {e['dist']} dispersion needs {' and '.join(need)}; {', '.join(missing)} missing")
        if e["dist"] == "uniform":
            lo, hi = _num(e.get("low"), f"{w}.low"), _num(e.get("high"), f"{w}.high")
            if not lo < hi:
                raise SpecError(f"{w}: low must be below high")
            disp = Dispersion(inst, var, "uniform", lo, hi, offset=offset)
        elif e["dist"] == "normal":
            mu, sd = _num(e.get("mean", 0.0), f"{w}.mean"), _num(e.get("std"), f"{w}.std")
            if sd <= 0:
                raise SpecError(f"{w}: std must be positive")
            lo = _num(e["low"], f"{w}.low") if "low" in e else -math.inf
            hi = _num(e["high"], f"{w}.high") if "high" in e else math.inf
            if not lo < hi or not (lo <= mu <= hi):
                raise SpecError(f"{w}: need low < mean < high")
            disp = Dispersion(inst, var, "normal", mu, sd, lo, hi, offset)
        else:
            raise SpecError(f"{w}: dist {e['dist']!r}: use 'uniform' or 'normal'")
        base = 0.0
        if offset:
            base = float(sc.parameters.get(inst, {}).get(var, itf[var].start if var in itf else 0.0))
            spec.nominal[disp.target] = base
        _check_target(disp, itf.get(var), w, base)
        if var in itf and itf[var].causality == "input" and (inst, var) in _connected_inputs():
            raise SpecError(f"{w}: {disp.target} is an input the Ares-I system connects (its value comes from "
                            "another role at every step); disperse a parameter, or an input the scenario holds")
        spec.dispersions.append(disp)
    if not spec.dispersions:
        raise SpecError(f"{path}: no [[dispersion]] entries")
    return spec
