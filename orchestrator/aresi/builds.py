"""The FMUs the application builds: the role FMUs and the parts to swap in, each with its defaults
(the nominal ascent's DefaultExperiment, and its inputs' start values at the nominal lift-off
state, liftoff.py), and the check that a folder holds them built from the present sources."""

from __future__ import annotations

from dataclasses import replace

from fmus import build as fmu_build
from fmus.build import FmuSpec

from .catalogue import NOMINAL_STEP_S, NOMINAL_STOP_S, ROLES, WRAPPERS
from .liftoff import liftoff_inputs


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
        FmuSpec("fmus.controller:ControllerFMU", name="AresiRollDriftController", defaults={"mode": 1}, **nominal,
                description="Flight controller for flight without roll control: the commanded quaternion is "
                            "recomputed with the actual roll angle (4.22-4.28); NMP filters on."),
        FmuSpec("fmus.rcs_pulsed:RcsPulsedFMU", **nominal),
        FmuSpec("fmus.rcs_pulsed:RcsPulsedFMU", name="AresiRCSDegraded", defaults={"authority": 0.25}, **nominal,
                description="Pulsed-thruster roll control system degraded to 25 % of its thrust."),
    ]
    return [_with_liftoff(s) for s in specs]


def fmus_ready(fmu_dir=None, names=None, quiet: bool = False):
    """The folder of the Ares-I FMUs, with those of `names` (all if None) that are missing or were
    built from other sources built now (fmus.build.fmus_ready)."""
    return fmu_build.fmus_ready(fmu_specs(), fmu_dir, names, quiet)
