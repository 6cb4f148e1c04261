"""The rigid 6-DOF vehicle: Appendix A integrated with fixed-step RK4.

State (named indices below): ECI position and velocity, the quaternion
C^{B/I}, body rates, and the two gimbal actuators (angle and rate). A
communication step h is cut into n = ceil(h / max_substep) equal RK4 steps, so
accuracy depends on max_substep, not on the caller's step. Inputs are held
over the step (zero-order hold). The quaternion is renormalised after each
sub-step (the RK4 drift is ~1e-12 per step; the renormalisation keeps the
norm at 1 to round-off over any run length).

Where it is built, a step runs in compiled_step.c, which repeats this module's arithmetic to the
last bit in a fifth of the time; `derivatives` and everything else stay here (compiled_step.py).
"""

from __future__ import annotations

import math

import numpy as np

from ..common.model import Model, ModelError
from ..common.quaternion import dcm_from_euler123, quat_derivative, quat_from_euler123
from . import compiled_step, earth
from .aerodynamics import AeroCoefficients, aero_force_moment, air_data, center_of_pressure_station
from .atmosphere import StandardAtmosphere
from .interface import VEHICLE
from .mass_properties import lever_arm_body
from .propulsion import cross, thrust_force_body
from .reference_data import ReferenceData
from .rigid_body import body_rate_derivative, rk4_step
from .tvc import ActuatorParams, actuator_rates, ideal_update
from .wind import WindProfile

# named state indices
RX, RY, RZ, VX, VY, VZ, Q1, Q2, Q3, Q4, WP, WQ, WR, DY, DZ, DYD, DZD = range(17)
N_STATE = 17

_shared_atmosphere: StandardAtmosphere | None = None
_shared_data: dict = {}


def shared_atmosphere() -> StandardAtmosphere:
    global _shared_atmosphere
    if _shared_atmosphere is None:
        _shared_atmosphere = StandardAtmosphere()
    return _shared_atmosphere


def shared_reference_data() -> ReferenceData:
    if "default" not in _shared_data:
        _shared_data["default"] = ReferenceData()
    return _shared_data["default"]


GROUND_ALTITUDE_FT = 0.0  # sea level: the reference model has no terrain; the pad is at 322 ft


class VehicleDynamics(Model):
    interface = VEHICLE
    shared_attributes = ("data", "atm", "_compiled")

    def __init__(self, data: ReferenceData | None = None, **values):
        self.data = data or shared_reference_data()
        self.atm = shared_atmosphere()
        super().__init__(**values)

    # ----------------------------------------------------------------- set-up
    def _initialize(self, t0: float) -> None:
        d = self.data
        g = d.geometry
        self.s_ref, self.b_ref = g.reference_area_ft2, g.reference_length_ft
        self.x_a, self.x_g = g.aero_reference_station_ft, g.gimbal_station_ft
        self._derive_tables()
        r0 = np.array([self.r0_eci_x, self.r0_eci_y, self.r0_eci_z])
        if np.linalg.norm(r0) < earth.R_POLAR_FT * 0.9:
            raise ModelError(f"vehicle: initial position |r0| = {np.linalg.norm(r0):.6g} ft is inside the Earth")
        th = (self.euler0_1, self.euler0_2, self.euler0_3)
        quat = quat_from_euler123(*th)
        c_bi = dcm_from_euler123(*th)
        # On the pad the vehicle turns with the Earth: V(0) = omega_e x r(0) (2.5),
        # omega_B(0) = C^{B/I} omega_e (Table 2.1's p and q).
        v0 = np.cross([0.0, 0.0, earth.OMEGA_EARTH_RAD_S], r0)
        w0 = c_bi @ np.array([0.0, 0.0, earth.OMEGA_EARTH_RAD_S])
        w0 = w0 + np.array([self.omega0_extra_p, self.omega0_extra_q, self.omega0_extra_r])
        x = np.zeros(N_STATE)
        x[RX:RZ + 1] = r0
        x[VX:VZ + 1] = v0
        x[Q1:Q4 + 1] = quat
        x[WP:WR + 1] = w0
        self.x = x
        # Launch-pad frame: origin at the liftoff point, axes (up, east, north) of its
        # geodetic vertical; Earth-fixed, so it turns with the Earth.
        self.h0, lat0 = earth.geodetic_altitude(*r0)
        self.pad_lat = lat0
        self.pad_lon_inertial0 = math.atan2(r0[1], r0[0])
        self.pad_axes = earth.launch_pad_axes(self.pad_lat, self.pad_lon_inertial0)  # Earth-fixed: constant
        self.pad_r0 = r0.copy()
        self.greenwich0 = self.pad_lon_inertial0 - d.initial.pad_longitude_rad
        self.t0 = t0
        self._derive_step()
        self._update_outputs(t0)

    # What the parameters and the reference data give: rebuilt, not serialized, when a state is
    # restored from bytes (Model.restore_serial_state).
    derived_attributes = ("_time_cache", "_env_key", "_env", "motor", "massprops", "aero", "act", "wind",
                          "_step_in", "_compiled")

    def _derive(self) -> None:
        self._derive_tables()
        self._derive_step()

    def _derive_tables(self) -> None:
        self._time_cache = {}
        self._env_key, self._env = None, None
        d = self.data
        self.motor = d.motor(self.thrust_scale)
        self.massprops = d.mass_properties(self.inertia_scale, self.cg_shift)
        self.aero = d.aero(self.cn_alpha_scale)
        self.act = ActuatorParams(self.tvc_limit, self.tvc_rate_limit, int(self.tvc_order), self.tvc_tau,
                                  self.tvc_wn, self.tvc_zeta)
        try:
            self.act.validate()
        except ValueError as exc:
            raise ModelError(f"vehicle: {exc}") from None
        self.wind = WindProfile(self.wind_peak_speed, self.wind_peak_altitude, self.wind_shear_thickness,
                                self.wind_decay_thickness, self.wind_surface_speed, self.wind_from_azimuth,
                                self.gust_speed, self.gust_center_altitude, self.gust_thickness)

    def _derive_step(self) -> None:
        try:
            self._step_in = compiled_step.status()
        except compiled_step.CompiledStepError as exc:
            raise ModelError(f"vehicle: {exc}") from None
        self._compiled = compiled_step.for_model(self) if self._step_in[0] == "compiled" else None

    def notes(self) -> list[str]:
        kind, why = self._step_in
        return [f"the vehicle steps in {'C' if kind == 'compiled' else 'Python'} ({why})"]

    # ------------------------------------------------------------- dynamics
    def derivatives(self, t: float, x: np.ndarray, u: tuple[float, float, float], out: dict | None = None):
        """dx/dt of Appendix A (A.1-A.5) with the actuator states; `out` collects diagnostics."""
        # Python floats, not numpy scalars: numpy-scalar arithmetic costs several times more, and this
        # function is about half of a co-simulation step (`aresi bench`, per-FMU do_step).
        rx, ry, rz, vx, vy, vz, q1, q2, q3, q4, p, q, r, x_dy, x_dz, x_dyd, x_dzd = x.tolist()
        quat = (q1, q2, q3, q4)
        dcmd_y, dcmd_z, t_rcs = u
        dy, dz = self._gimbal(x_dy, x_dz)
        (ms, h, lat, c00, c01, c02, c10, c11, c12, c20, c21, c22, vm, mach, qbar, alpha, beta, coef, f_aero, m_aero,
         thrust, lever_g, gx, gy, gz) = self._env_at(t, rx, ry, rz, vx, vy, vz, q1, q2, q3, q4)
        m = ms.mass
        f_rkt = thrust_force_body(thrust, dy, dz)
        m_rkt = cross(lever_g, f_rkt)

        fbx = f_aero[0] + f_rkt[0]
        fby = f_aero[1] + f_rkt[1]
        fbz = f_aero[2] + f_rkt[2]
        # A.2-A.3: C^{I/B} = C^T
        ax = (c00 * fbx + c10 * fby + c20 * fbz) / m + gx
        ay = (c01 * fbx + c11 * fby + c21 * fbz) / m + gy
        az = (c02 * fbx + c12 * fby + c22 * fbz) / m + gz

        inertia = ms.inertia_rows
        wdot = body_rate_derivative(inertia, (p, q, r),
                                    (m_aero[0] + m_rkt[0] + t_rcs, m_aero[1] + m_rkt[1], m_aero[2] + m_rkt[2]),
                                    ms.inertia_inv)
        qd = quat_derivative(quat, p, q, r)

        dx = np.empty(N_STATE)
        dx[RX], dx[RY], dx[RZ] = vx, vy, vz
        dx[VX], dx[VY], dx[VZ] = ax, ay, az
        dx[Q1], dx[Q2], dx[Q3], dx[Q4] = qd
        dx[WP], dx[WQ], dx[WR] = wdot
        if self.act.order == 0:
            dx[DY:] = 0.0
        else:
            dx[DY], dx[DYD] = actuator_rates(self.act, dcmd_y, x_dy, x_dyd)
            dx[DZ], dx[DZD] = actuator_rates(self.act, dcmd_z, x_dz, x_dzd)
        if out is not None:
            out.update(h=h, lat=lat, mach=mach, qbar=qbar, alpha=alpha, beta=beta, vm=vm, thrust=thrust,
                       f_rkt=f_rkt, mass=m, cg=ms.cg_s, inertia=inertia, coef=coef, dy=dy, dz=dz)
        return dx

    def _gimbal(self, x_dy: float, x_dz: float) -> tuple[float, float]:
        """The gimbal angles the forces use: the actuator states, within the limit for a lagged actuator."""
        if self.act.order == 0:
            return x_dy, x_dz
        lim = self.act.limit
        return min(lim, max(-lim, x_dy)), min(lim, max(-lim, x_dz))

    def _env_at(self, t, rx, ry, rz, vx, vy, vz, q1, q2, q3, q4) -> tuple:
        # What depends on time, position, velocity and attitude alone (mass properties, air data,
        # aerodynamics, thrust, gravity) is kept from the last evaluation: the outputs at the end of a
        # step and the first RK4 stage of the next are taken at the same time and state.
        key = (t, rx, ry, rz, vx, vy, vz, q1, q2, q3, q4)
        if key != self._env_key:
            self._env = self._environment(t, rx, ry, rz, vx, vy, vz, q1, q2, q3, q4)
            self._env_key = key
        return self._env

    def _environment(self, t, rx, ry, rz, vx, vy, vz, q1, q2, q3, q4) -> tuple:
        # RK4 evaluates at t, t + dt/2 twice and t + dt, and the outputs at t + dt again: the
        # properties that depend on time alone are computed once per distinct time.
        cache = self._time_cache
        hit = cache.get(t)
        if hit is None:
            consumed = self.motor.propellant_consumed(t)
            hit = (consumed, self.massprops.at(consumed))
            if len(cache) > 4:
                cache.clear()
            cache[t] = hit
        ms = hit[1]
        h, lat = earth.geodetic_altitude(rx, ry, rz)
        rho, p0, a = self.atm(h)
        # C^{B/I} of eq 2.14, element by element
        c00, c01, c02 = 1 - 2 * (q2 * q2 + q3 * q3), 2 * (q1 * q2 + q3 * q4), 2 * (q1 * q3 - q2 * q4)
        c10, c11, c12 = 2 * (q1 * q2 - q3 * q4), 1 - 2 * (q1 * q1 + q3 * q3), 2 * (q2 * q3 + q1 * q4)
        c20, c21, c22 = 2 * (q1 * q3 + q2 * q4), 2 * (q2 * q3 - q1 * q4), 1 - 2 * (q1 * q1 + q2 * q2)

        # Air-relative velocity (2.23-2.24), wind from the local (east, north) axes.
        we = earth.OMEGA_EARTH_RAD_S
        vrx, vry, vrz = vx + we * ry, vy - we * rx, vz
        w_e, w_n = self.wind.east_north(h)
        if w_e != 0.0 or w_n != 0.0:
            lon = math.atan2(ry, rx)
            sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
            vrx -= -so * w_e - sl * co * w_n
            vry -= co * w_e - sl * so * w_n
            vrz -= cl * w_n
        vm_b = (c00 * vrx + c01 * vry + c02 * vrz,
                c10 * vrx + c11 * vry + c12 * vrz,
                c20 * vrx + c21 * vry + c22 * vrz)
        vm, mach, qbar, alpha, beta = air_data(vm_b, rho, a)
        coef = self.aero.at(mach)
        lever_a = lever_arm_body((self.x_a, 0.0, 0.0), ms.cg_s)
        f_aero, m_aero = aero_force_moment(coef, qbar, alpha, beta, self.aero.base_force(h), self.s_ref,
                                           self.b_ref, lever_a)
        thrust = self.motor.thrust(t, p0)
        lever_g = lever_arm_body((self.x_g, 0.0, 0.0), ms.cg_s)
        gx, gy, gz = earth.gravity_eci(rx, ry, rz)
        return (ms, h, lat, c00, c01, c02, c10, c11, c12, c20, c21, c22, vm, mach, qbar, alpha, beta, coef, f_aero,
                m_aero, thrust, lever_g, gx, gy, gz)

    # A communication step is cut into RK4 substeps; a step that would need more than this many is not
    # a step of an ascent (the whole 120 s flight is 12,000 substeps of 0.01 s).
    MAX_SUBSTEPS = 10_000_000

    def _step(self, t: float, h: float) -> None:
        if not math.isfinite(t) or not h / self.max_substep <= self.MAX_SUBSTEPS:
            raise ModelError(f"vehicle: a step of {h:g} s from t = {t:g} s would take more than "
                             f"{self.MAX_SUBSTEPS:,} internal steps of {self.max_substep:g} s; take shorter "
                             "communication steps")
        n = max(1, math.ceil(h / self.max_substep - 1e-9))
        x_start = self.x
        if self._compiled is not None:
            x = x_start.copy()
            failed_at = self._compiled.step(x, t, h, n, self.delta_y_cmd, self.delta_z_cmd, self.T_rcs)
            if failed_at is not None:
                raise ModelError(f"vehicle: state became non-finite at t = {failed_at:g} s")
            self.x = x
            self._outputs_from_compiled(t + h)
        else:
            self.x = self._python_step(t, h, n, x_start.copy())
            self._update_outputs(t + h)
        if self.altitude < GROUND_ALTITUDE_FT:
            # The model has no ground: what follows would be a vehicle flying through the Earth.
            below = self.altitude
            self.x = x_start  # the step is refused, the state left at its start
            self._update_outputs(t)
            raise ModelError(f"altitude = {below:.1f} ft at t = {t + h:g} s is below the ground "
                             f"({GROUND_ALTITUDE_FT:g} ft geodetic): the vehicle has come down and the run "
                             "cannot go on")

    def _python_step(self, t: float, h: float, n: int, x: np.ndarray) -> np.ndarray:
        """n RK4 sub-steps from t (compiled_step.c repeats this)."""
        dt = h / n
        u = (self.delta_y_cmd, self.delta_z_cmd, self.T_rcs)
        f = self.derivatives
        for k in range(n):
            ts = t + k * dt
            if self.act.order == 0:
                x[DY] = ideal_update(self.act, u[0], x[DY], dt)
                x[DZ] = ideal_update(self.act, u[1], x[DZ], dt)
            x = rk4_step(f, ts, x, dt, u)
            x[Q1:Q4 + 1] /= math.sqrt(x[Q1] ** 2 + x[Q2] ** 2 + x[Q3] ** 2 + x[Q4] ** 2)
            if not np.all(np.isfinite(x)):
                raise ModelError(f"vehicle: state became non-finite at t = {ts:g} s")
        return x

    # --------------------------------------------------------------- outputs
    def _update_outputs(self, t: float) -> None:
        x = self.x.tolist()
        # the outputs need the environment and the thrust force, not the derivatives
        (ms, h, lat, *_, vm, mach, qbar, alpha, beta, coef, f_aero, m_aero, thrust, lever_g, gx, gy, gz) = \
            self._env_at(t, *x[RX:Q4 + 1])
        self._set_outputs(t, x, h, lat, vm, mach, qbar, alpha, beta, coef, thrust, ms.mass, ms.cg_s[0],
                          ms.inertia_rows[0], ms.inertia_rows[4], ms.inertia_rows[8])

    def _outputs_from_compiled(self, t: float) -> None:
        (h, lat, vm, mach, qbar, alpha, beta, *coef, thrust, mass, cg_x, _, _, ixx, iyy, izz) = \
            self._compiled.out.tolist()
        self._set_outputs(t, self.x.tolist(), h, lat, vm, mach, qbar, alpha, beta, AeroCoefficients(*coef), thrust,
                          mass, cg_x, ixx, iyy, izz)

    def _set_outputs(self, t, x, h, lat, vm, mach, qbar, alpha, beta, coef, thrust, mass, cg_x, ixx, iyy,
                     izz) -> None:
        # Python floats, not numpy scalars: every reader of an output computes with them
        dy, dz = self._gimbal(x[DY], x[DZ])
        self.r_eci_x, self.r_eci_y, self.r_eci_z = x[RX], x[RY], x[RZ]
        self.v_eci_x, self.v_eci_y, self.v_eci_z = x[VX], x[VY], x[VZ]
        self.q1, self.q2, self.q3, self.q4 = x[Q1], x[Q2], x[Q3], x[Q4]
        self.p, self.q, self.r = x[WP], x[WQ], x[WR]
        self.alpha, self.beta, self.mach, self.qbar, self.v_rel = alpha, beta, mach, qbar, vm
        self.altitude, self.latitude, self.thrust = h, lat, thrust
        self.F_rkt_x, self.F_rkt_y, self.F_rkt_z = thrust_force_body(thrust, dy, dz)
        self.delta_y, self.delta_z = dy, dz
        self.mass = mass
        self.cg_x = cg_x
        self.x_cg = self.x_g - cg_x
        self.x_cp = cg_x - center_of_pressure_station(coef, 0.0, self.x_a, self.b_ref)
        self.Ixx, self.Iyy, self.Izz = ixx, iyy, izz
        self.C_N_alpha = coef.C_N_alpha
        # Launch-pad frame: rotate the displacement into the Earth-fixed axes of the pad.
        ang = earth.OMEGA_EARTH_RAD_S * (t - self.t0)
        ca, sa = math.cos(ang), math.sin(ang)
        # position in the Earth-fixed frame aligned with ECI at t0
        rx, ry, rz = x[RX], x[RY], x[RZ]
        ex, ey = ca * rx + sa * ry, -sa * rx + ca * ry
        dr = np.array([ex, ey, rz]) - self.pad_r0
        self.pos_pad_up, self.pos_pad_east, self.pos_pad_north = self.pad_axes @ dr
