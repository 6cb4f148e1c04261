"""The vehicle's communication step through its C twin, compiled_step.c, where that is built.

The C step repeats dynamics.py's RK4 sub-steps and the environment its outputs read, operation for
operation, so a run gives the same numbers to the last bit either way; the vehicle's doStep takes a
fifth of the time (`aresi bench`), and a whole run in-process about half. `pip install` builds it
(setup.py) when a C compiler is at hand; without one, or when the binary was built from another
version of compiled_step.c, the vehicle steps in Python.

ARESI_VEHICLE_STEP chooses: `auto` (the default: compiled where it is built and current), `python`,
or `compiled` (an error where it is not built: for checks that must measure the compiled step).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

from . import earth
from .aerodynamics import COEFFICIENTS

ENV_VAR = "ARESI_VEHICLE_STEP"
CHOICES = ("auto", "python", "compiled")
SOURCE = Path(__file__).with_name("compiled_step.c")
# what the C step writes at the end of a step, in its order (O_* in compiled_step.c)
OUT_NAMES = ("altitude", "latitude", "v_rel", "mach", "qbar", "alpha", "beta", *COEFFICIENTS, "thrust", "mass",
             "cg_x", "cg_y", "cg_z", "Ixx", "Iyy", "Izz")

_module = None  # the extension, once imported
_why_not = None  # or why it cannot be used


class CompiledStepError(ValueError):
    """ARESI_VEHICLE_STEP asks for what cannot be had; the message says why."""


def _extension():
    """(module, None) or (None, why the compiled step is not used)."""
    global _module, _why_not
    if _module is None and _why_not is None:
        try:
            from . import _compiled_step as mod
        except ImportError as exc:
            if any(SOURCE.parent.glob("_compiled_step*.so")):
                _why_not = f"built but cannot be loaded here ({exc})"
            else:
                _why_not = "not built: `pip install .` builds it where a C compiler is at hand"
        else:
            try:
                digest = hashlib.sha256(SOURCE.read_bytes()).hexdigest()
            except OSError:
                digest = None
            if mod.SOURCE_SHA256 != digest:
                _why_not = (f"{Path(mod.__file__).name} was built from another version of {SOURCE.name}; "
                            "`pip install .` rebuilds it")
            else:
                _module = mod
    return _module, _why_not


def choice() -> str:
    """ARESI_VEHICLE_STEP, checked: one of CHOICES."""
    value = os.environ.get(ENV_VAR, "auto").strip().lower() or "auto"
    if value not in CHOICES:
        raise CompiledStepError(f"{ENV_VAR}={os.environ[ENV_VAR]!r}: must be one of {', '.join(CHOICES)}")
    return value


def status() -> tuple[str, str]:
    """("compiled" or "python", why), for what the vehicle's step runs in under ARESI_VEHICLE_STEP."""
    choice_ = choice()
    if choice_ == "python":
        return "python", f"{ENV_VAR}=python"
    mod, why = _extension()
    if mod is None:
        if choice_ == "compiled":
            raise CompiledStepError(f"{ENV_VAR}=compiled: the compiled vehicle step is {why}")
        return "python", f"the compiled step is {why}"
    return "compiled", str(Path(mod.__file__).name)


class CompiledStep:
    """One vehicle's tables and parameters, packed once for the C step. They never change, so a
    model and its saved states share one (only `out`, written and read within a step, is
    scratch). It pickles as its packed array."""

    def __init__(self, blob: np.ndarray, sizes: tuple[int, ...]):
        mod, why = _extension()
        if mod is None:
            raise CompiledStepError(f"the compiled vehicle step is {why}")
        self._blob, self._sizes = blob, sizes
        self._step = mod.step
        if mod.N_OUT != len(OUT_NAMES):  # the two files disagree: a fault of ours, not the user's
            raise RuntimeError(f"{SOURCE.name} writes {mod.N_OUT} outputs, compiled_step.py reads {len(OUT_NAMES)}")
        self._core = mod.new(blob, sizes)
        self.out = np.empty(mod.N_OUT)

    def __reduce__(self):
        return CompiledStep, (self._blob, self._sizes)

    def __deepcopy__(self, memo):
        return self

    def step(self, x: np.ndarray, t: float, h: float, n: int, u_y: float, u_z: float, t_rcs: float):
        """Advance x (17 float64 values, in place) over [t, t + h] in n RK4 sub-steps; None, or the
        start time of the sub-step whose state became non-finite. `out` then holds OUT_NAMES at t + h."""
        return self._step(self._core, x, self.out, t, h, n, u_y, u_z, t_rcs)


def for_model(model) -> CompiledStep:
    """The compiled step for a VehicleDynamics whose tables are set up (status() says whether to use it)."""
    act, w, motor, mp, aero = model.act, model.wind, model.motor, model.massprops, model.aero
    scale = [aero.scale_cn_alpha if k in aero._scaled else 1.0 for k in range(len(COEFFICIENTS))]
    atm = model.atm._t
    params = [
        earth.MU_FT3_S2, earth.R_EQUATOR_FT, earth.R_POLAR_FT, earth.R_EQUATOR_FT ** 2, earth.R_POLAR_FT ** 2,
        earth.J2, earth.J3, earth.J4, earth.OMEGA_EARTH_RAD_S, earth.FLATTENING_FACTOR,
        model.s_ref, model.b_ref, model.x_a, model.x_g,
        motor.exit_area, motor.burnout_time, motor.thrust_scale, motor.total_propellant,
        mp.m0, mp.inertia_scale, mp.cg_shift_ft,
        atm.x0, atm.dx,
        act.order, act.limit, act.rate_limit, act.tau, act.wn, act.zeta,
        w.peak_speed, w.peak_altitude, w.shear_thickness, w.decay_thickness, w.surface_speed, w.from_azimuth,
        w.gust_speed, w.gust_center_altitude, w.gust_thickness,
        *scale,
    ]
    parts = [params,
             motor.t_vac.x, motor.t_vac.y, motor.mdot.x, motor.mdot.y,
             mp._all.x, *mp._all.cols,
             aero._all.x, *aero._all.cols,
             aero.base_force.x, aero.base_force.y,
             motor._cum,
             atm.cols["rho"], atm.cols["p"], atm.cols["a"]]
    blob = np.concatenate([np.asarray(p, dtype=np.float64) for p in parts])
    sizes = (len(motor.t_vac.x), len(motor.mdot.x), len(mp._all.x), len(aero._all.x), len(aero.base_force.x),
             atm.n)
    return CompiledStep(blob, sizes)
