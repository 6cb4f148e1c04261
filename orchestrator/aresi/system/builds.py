"""The FMUs the application builds: the role FMUs and the parts to swap in, each with its defaults
(the nominal ascent's DefaultExperiment, and its inputs' start values at the nominal lift-off
state, liftoff.py), and the check that a folder holds them built from the present sources."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from aresi_cosim.fmus import build as fmu_build
from aresi_cosim.fmus.build import FmuBuildError, FmuSpec

from .catalogue import NOMINAL_STEP_S, NOMINAL_STOP_S, ROLES, WRAPPERS
from .liftoff import liftoff_inputs
from .names import is_path


def _with_liftoff(spec: FmuSpec) -> FmuSpec:
    """spec with its inputs' start values at the nominal lift-off state (its own defaults on top)."""
    itf = spec.wrapper_class().model_class.interface
    starts = {n: v for n, v in liftoff_inputs().get(itf.role, {}).items() if n in itf.by_name}
    return replace(spec, defaults={**starts, **spec.defaults})


def fmu_specs() -> list[FmuSpec]:
    """Every FMU the build makes: the role FMUs, then the parts to swap in."""
    nominal = {"default_stop_time": NOMINAL_STOP_S, "default_step": NOMINAL_STEP_S}
    specs = [
        *(FmuSpec(WRAPPERS[role][0], **nominal) for role in ROLES),
        # Parts to swap in. A user sees each as a distinct part, though each is a role FMU with
        # other defaults: the controller that tolerates uncontrolled roll (4.22-4.28, the
        # dissertation's recommendation), the pulsed-thruster RCS hardware, and that hardware at a
        # quarter of its authority.
        FmuSpec("aresi_cosim.fmus.controller:ControllerFMU", name="AresiRollDriftController", defaults={"mode": 1}, **nominal,
                description="Flight controller for flight without roll control: the commanded quaternion is "
                            "recomputed with the actual roll angle (4.22-4.28); NMP filters on."),
        FmuSpec("aresi_cosim.fmus.rcs_pulsed:RcsPulsedFMU", **nominal),
        FmuSpec("aresi_cosim.fmus.rcs_pulsed:RcsPulsedFMU", name="AresiRCSDegraded", defaults={"authority": 0.25}, **nominal,
                description="Pulsed-thruster roll control system degraded to 25 % of its thrust."),
    ]
    return [_with_liftoff(s) for s in specs]


def fmus_ready(fmu_dir=None, names=None, quiet: bool = False):
    """The folder of the Ares-I FMUs, with those of `names` (all if None) that are missing or were
    built from other sources built now (fmus.build.fmus_ready)."""
    return fmu_build.fmus_ready(fmu_specs(), fmu_dir, names, quiet)


def fmu_names() -> list[str]:
    """The names of the FMUs the build makes, in fmu_specs() order."""
    return [s.fmu_name for s in fmu_specs()]


def fmu_file(text: str, where: str, fmu_dir=None, build_missing: bool = True) -> Path:
    """The FMU file that `text` names (a built FMU's name, or a path: names.is_path), with a built one made first
    when it is missing or was built from other sources (and build_missing). `where` starts messages."""
    from ...cosim.errors import InvalidInput, MissingFile, did_you_mean

    if is_path(text):
        path = Path(text)
        if not path.is_file():
            raise MissingFile(f"{where}: no such FMU file")
        return path
    names = fmu_names()
    text = str(text)
    if text not in names:
        raise InvalidInput(f"{where}: no built FMU is named {text!r}{did_you_mean(text, names)}; the built ones: "
                           f"{', '.join(names)} (`aresi fmus`), or give a path to an .fmu file")
    folder = fmus_ready(fmu_dir, {text}) if build_missing else Path(fmu_dir or fmu_build.default_fmu_dir())
    path = folder / f"{text}.fmu"
    if not path.is_file():
        raise MissingFile(f"{where}: {path}: no such FMU (run `aresi build`)")
    return path


def default_fmu_dir() -> Path:
    """Where the FMUs are built unless told: fmus/ of a source checkout, else the user's cache."""
    return fmu_build.default_fmu_dir()


def fmu_inventory(fmu_dir=None) -> dict:
    """What `aresi fmus` lists: the FMU folder, whose it is, and for each FMU the build makes whether
    the folder holds it ("fmi2") and its FMI 3.0 twin in fmi3/ ("fmi3") built from the present
    sources ("current"), from others ("stale") or not at all ("missing"), "state" being "current"
    only when both are; the whole system's files of both versions beside them."""
    given = fmu_dir is not None
    folder = Path(fmu_dir) if given else default_fmu_dir()
    if folder.exists() and not folder.is_dir():
        raise FmuBuildError(f"{folder}: not a folder (the FMU folder must be one, or not exist yet)")
    if given:
        kind = "given"
    elif folder == fmu_build.ROOT / "fmus":
        kind = "checkout"
    else:
        kind = "per-user cache"
    specs = fmu_specs()
    states = fmu_build.version_states(folder, specs)
    rows = []
    for s in specs:
        name = s.fmu_name
        two, three = states[name]
        state = "current" if two == three == "current" else "missing" if two == three == "missing" else "stale"
        rows.append({"name": name, "state": state, "fmi2": two, "fmi3": three, "path": str(folder / f"{name}.fmu"),
                     "fmi3_path": str(folder / fmu_build.FMI3_DIR / f"{name}.fmu"),
                     "role": s.wrapper_class().model_class.interface.role,
                     "description": s.description or s.wrapper_class().fmu_description})
    system = [{"name": f, "present": (folder / f).is_file(), "fmi3_present": (folder / fmu_build.FMI3_DIR / f).is_file()}
              for f in ("AresI.ssp", "AresISystem.fmu")]
    return {"folder": str(folder), "kind": kind, "fmus": rows, "system": system}

