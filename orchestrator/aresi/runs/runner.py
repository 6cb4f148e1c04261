"""Running the Ares-I system: the slaves for its roles (FMUs or in-process wrappers), a scenario
through the master, and the system exported as SSP."""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

from fmpy import read_model_description

from aresi_cosim.components.common.units import si_signature
from aresi_cosim.fmus.build import FMI3_DIR, default_fmu_dir

from ...cosim.backends.versions import open_fmu
from ...cosim.backends.inprocess import InProcessSlave
from ...cosim.master import Event
from ...cosim.ssp import write_ssp
from ...cosim.recorder import Recorder
from ...cosim.system import Results, System, nest
from . import run_cache
from ..system.builds import fmu_file, fmu_specs, fmus_ready
from ..system.names import is_path
from ..system.catalogue import MODEL_CLASSES, ROLES, WRAPPERS
from .outcomes import LOC_SIGNALS, loss_of_control_at
from ..system.roles import aresi_wiring_for, check_role
from .run_request import RunRequest
from ..system.scenarios import Scenario, ScenarioError, get_scenario
from ...cosim.errors import InvalidInput, MissingFile, did_you_mean
from ...cosim.values import shown

# What a run records by default, by role: the variables each role's interface marks recorded (its
# outputs but those a reader of the flight has no use for, and the inputs worth seeing beside them)
RECORD = {role: list(MODEL_CLASSES[role].interface.recorded) for role in ROLES}


def scenario_parameters(scenario: Scenario, overrides: dict | None = None) -> dict:
    """The scenario's parameters with the overrides on top, by role (values as given: each is
    checked where it is set)."""
    params = {k: dict(v) for k, v in scenario.parameters.items()}
    for inst, vals in nest(overrides).items():
        params.setdefault(inst, {}).update(vals)
    unknown = set(params) - set(ROLES)
    if unknown:
        first = sorted(unknown)[0]
        raise InvalidInput(f"unknown instance {first!r}{did_you_mean(first, ROLES)}: the roles are {list(ROLES)}")
    return params


def variant_of(swaps: dict | None, overrides: dict | None, checksums: dict, settings: dict | None = None) -> dict:
    """How a run differs from its scenario, for its summary: swapped FMUs by role, file name and the
    digest the run computed when it loaded them (a built FMU named by its name is its file); the
    overrides; settings: another stop time, step or algorithm."""
    return {"swaps": {role: {"file": Path(p).name if is_path(str(p)) else f"{p}.fmu", "sha256": checksums.get(role)}
                      for role, p in sorted((swaps or {}).items())},
            "overrides": nest(overrides), **(settings or {})}


def settings_of(sc: Scenario, stop_time, step, algorithm: str, stop_on_loss_of_control: bool = False) -> dict:
    """What a run sets differently from its scenario besides swaps and parameters."""
    out: dict = {}
    if stop_time is not None and stop_time != sc.stop_time:
        out["stop_time_s"] = stop_time
    if step is not None and step != sc.step:
        out["step_s"] = step
    name = algorithm if isinstance(algorithm, str) else getattr(algorithm, "name", type(algorithm).__name__)
    if name != "jacobi":
        out["algorithm"] = name
    if stop_on_loss_of_control:
        out["stop_on_loss_of_control"] = True
    return out


def _origins(sc: Scenario, overrides: dict | None, overrides_from: str):
    """where(role, variable) -> how the user wrote the value set there, for messages."""
    nested = nest(overrides)

    def where(role, var):
        if var in nested.get(role, {}):
            return f"{overrides_from} {role}.{var}={shown(nested[role][var])}"
        return f"{sc.origin}: parameters.{role}.{var}"
    return where


def _component_source(role: str, comp: str | None, backend: str, fmu_dir: Path | None, fmi: int = 2):
    """('fmu', path) or ('class', wrapper class) for a role's component name or path; fmi 3: the
    built FMU's FMI 3.0 twin (fmus/fmi3/)."""
    if comp is None:
        comp = WRAPPERS[role][1]
    if is_path(comp):
        return "fmu", Path(comp)
    specs = {s.fmu_name: s for s in fmu_specs()}
    if comp not in specs:
        raise ScenarioError(f"{role}: unknown component {comp!r}{did_you_mean(comp, specs)}; built ones: "
                            f"{', '.join(specs)} (`aresi fmus`), or a path to an .fmu file")
    if backend == "fmu":
        path = Path(fmu_dir or default_fmu_dir()) / (f"{FMI3_DIR}/{comp}.fmu" if fmi == 3 else f"{comp}.fmu")
        if not path.is_file():
            raise MissingFile(f"{path}: no such FMU")
        return "fmu", path
    spec = specs[comp]
    cls = spec.wrapper_class()
    if spec.defaults:
        cls = type(comp, (cls,), {"parameter_defaults": {**cls.parameter_defaults, **spec.defaults}})
    return "class", cls


def make_slaves(backend: str = "inprocess", fmu_dir: Path | None = None, swaps: dict | None = None,
                components: dict | None = None, build_missing: bool = True, fmi: int = 2) -> dict:
    """One slave per role: the wrapper class in-process, or the built FMU through fmpy.
    components: role -> FMU name or path chosen by the scenario; swaps: role -> another FMU, a built
    one's name or a path (the CLI's --set), always run through fmpy and checked against the role. build_missing: build
    the FMUs needed that are missing or from other sources first (builds.fmus_ready)."""
    if backend not in ("inprocess", "fmu"):
        raise InvalidInput(f"unknown backend {backend!r}: use 'inprocess' or 'fmu'")
    if fmi not in (2, 3) or isinstance(fmi, bool):
        raise InvalidInput(f"fmi={fmi!r}: the built FMUs are FMI 2 or FMI 3 ones (fmi=2 or fmi=3)")
    swaps = swaps or {}
    bad = set(swaps) - set(ROLES)
    if bad:
        first = sorted(bad)[0]
        raise ScenarioError(f"--set {first}=...: unknown role{did_you_mean(first, ROLES)}; the roles are {list(ROLES)}")
    # the FMUs the user named first: before anything else is built
    swaps = {role: fmu_file(text, f"--set {role}={text}", fmu_dir, build_missing) for role, text in swaps.items()}
    if backend == "fmu" and build_missing:
        names = {(components or {}).get(r) or WRAPPERS[r][1] for r in ROLES if r not in swaps}
        fmu_dir = fmus_ready(fmu_dir, {n for n in names if not is_path(n)})
    slaves = {}
    try:
        # the FMUs the user named first: a mistake in them is reported before a missing build
        for role in sorted(ROLES, key=lambda r: r not in swaps):
            if role in swaps:
                kind, src = "fmu", Path(swaps[role])
            else:
                kind, src = _component_source(role, (components or {}).get(role), backend, fmu_dir, fmi)
            if kind == "fmu":
                slaves[role] = open_fmu(src, role)
                check_role(slaves[role], role)
            else:
                slaves[role] = InProcessSlave(src, role, si_signature)
    except BaseException:
        for s in slaves.values():
            s.close()
        raise
    return {role: slaves[role] for role in ROLES}


def run(scenario="nominal", /, **options) -> Results:
    """Run a scenario (a shipped name, a TOML path, a Scenario, or a RunRequest) and return its recorded
    signals. The options are RunRequest's fields (run_request.py), by keyword:
    `run("nominal", stop_time=30)`; a misspelt one is a TypeError naming it.

    backend: "fmu" (the default, as `aresi run`'s) flies the built FMUs, building any that are
    missing; "inprocess" the same wrapper classes in this process, the same numbers to the last bit
    in about half the time (what the analyses and the tests that fly many ascents take). fmi: 2
    (the default) or 3, the FMI version of the built FMUs the fmu backend flies (fmus/fmi3/ for 3).

    sink: an object with header(names) and row(t, values), given every communication point as it
    is reached (results/CsvSink streams them to disk). progress: callable(t, t_stop) or None.
    rates: {role: m} to step a role every m base steps. keep=False keeps only the last point in
    memory (stream the rest to a sink). If the run fails, the exception carries the partial Results
    as `exc.partial_results`. overrides_from: how messages name where the overrides came from
    (the CLI says "--param"). record_patterns: globs over "instance.variable" to record instead
    (the CLI's --record). output_interval: record every so many seconds (a whole number of steps).

    Every value set (parameters, overrides, held inputs, events) passes cosim.values.check_value:
    a value its variable's declaration or its route refuses ends the set-up with a message naming
    its origin, before anything runs.

    overrides: {"instance.variable": value} (the form of the CLI's --param; the older nested
    {instance: {variable: value}} is taken too). events: more events on top of the scenario's, each an
    Event or {"time": s, "set": "instance.variable", "value": x}, as a scenario file writes them.

    stop_on_loss_of_control: end the run at the first recorded point where control is lost
    (outcomes.loss_of_control_at); the Results' `stopped` says when and why.

    reuse: with ARESI_RUN_CACHE set (run_cache), an in-process run of the package's own components
    that streams nothing, reports no progress and uses the shipped reference data may be read back
    from an earlier identical run; reuse=False always flies (the benchmark's timings).
    """
    req = RunRequest.of(scenario, **options)
    sc = get_scenario(req.scenario)
    if req.events:
        sc = replace(sc, events=[*sc.events, *(_event(e, k) for k, e in enumerate(req.events))])
    # a component given as an .fmu file runs its own binary, which the key's code digest does not cover
    fmu_files = any(is_path(str(c)) for c in sc.components.values())
    if req.cacheable() and not fmu_files and run_cache.folder() is not None:
        parts = {**req.key_parts(), "scenario": repr(sc), "events": None, "vehicle_step": _vehicle_step()}
        res = run_cache.cached("run", parts, lambda: run(req.changed(scenario=sc, events=None, reuse=False)))
    else:
        res = _fly(req, sc)
    # what the run's summary records of how it differs from its scenario, as `aresi run` writes it
    res.variant = variant_of(req.swaps, req.overrides, res.checksums,
                             settings_of(sc, req.stop_time, req.step, req.algorithm, req.stop_on_loss_of_control))
    return res


def _fly(req: RunRequest, sc) -> Results:
    params = scenario_parameters(sc, req.overrides)
    slaves = make_slaves(req.backend, req.fmu_dir, req.swaps, sc.components, req.build_missing, req.fmi)
    system = System(slaves, aresi_wiring_for(lambda i, v: v in slaves[i].vr), name=sc.name,
                    rates={**sc.rates, **(req.rates or {})})
    try:
        if req.data is not None:
            slaves["vehicle"].model.data = req.data
        where = _origins(sc, req.overrides, req.overrides_from)
        for role, vals in params.items():
            system.set_start_values(role, vals, lambda var, role=role: where(role, var))
        for (inst, var), value in sc.held.items():
            system.hold(inst, var, value, f"{sc.origin}: held.{inst}.{var}")
        if req.record_patterns:
            rec = system.select(req.record_patterns, "--record")
        elif req.record or sc.record:  # asked for by name: every name must exist
            rec = req.record or sc.record
            Recorder.check(slaves, rec, "record" if req.record else f"{sc.origin}: record")
        else:  # a replacement may lack a diagnostic the Ares-I parts have; record what it has
            rec = {i: [v for v in vs if v in slaves[i].vr] for i, vs in RECORD.items()}
        stop_when = None
        if req.stop_on_loss_of_control:
            names = {f"{i}.{v}" for i, vs in rec.items() for v in vs}
            need = [n for n in LOC_SIGNALS if n not in names]
            if need:
                raise InvalidInput(f"--stop-on-loss-of-control needs {', '.join(need)} recorded")
            stop_when = loss_of_control_at
        res = system.simulate(req.stop_time or sc.stop_time, step=req.step or sc.step, algorithm=req.algorithm, record=rec,
                              events=sc.events, sink=req.sink, progress=req.progress, label=sc.name, keep=req.keep,
                              step_timeout=req.step_timeout, output_interval=req.output_interval,
                              stop_when=stop_when)
    finally:
        system.close()
    return res


def _event(e, k: int) -> Event:
    if isinstance(e, Event):
        return e
    where = f"events[{k}]"
    if not isinstance(e, dict) or set(e) - {"time", "set", "value"} or not {"time", "set", "value"} <= set(e):
        raise InvalidInput(f"{where}: an Event, or a dict with exactly time, set and value")
    instance, _, variable = str(e["set"]).partition(".")
    if not instance or not variable:
        raise InvalidInput(f"{where}: set {e['set']!r}: expected \"INSTANCE.VARIABLE\"")
    return Event(float(e["time"]), instance, variable, e["value"], where)


def _vehicle_step() -> str:
    """What the vehicle steps in under ARESI_VEHICLE_STEP ("compiled" or "python"), for the run cache's
    key: a run asked for in Python is not read back from one flown in C, though the numbers agree to
    the bit. A value the vehicle will refuse is keyed as it is written; the run then fails as usual."""
    from aresi_cosim.components.vehicle import compiled_step
    try:
        return compiled_step.status()[0]
    except compiled_step.CompiledStepError:
        return os.environ.get(compiled_step.ENV_VAR, "")


def run_inprocess(scenario="nominal", /, **options) -> Results:
    return run(scenario, backend="inprocess", **options)


def export_ssp(path, fmu_dir: Path | None = None, scenario="nominal") -> Path:
    """Write the Ares-I system as an SSP archive: the role FMUs of a scenario (not its events), the
    wiring, the scenario's parameters and held inputs as per-component .ssv bindings, and its stop
    time and step as the DefaultExperiment (with the OSP step annotation libcosim reads)."""
    sc = get_scenario(scenario)
    params = scenario_parameters(sc)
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
