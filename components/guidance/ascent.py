"""Ascent guidance for the ISS mission: vertical rise, roll/pitch transition, gravity turn.

Frames: the liftoff attitude (latched from the vehicle at initialisation) has
body x up, y north, z west (section 2.2.7). The transition ends at
C2(theta) C1(phi) C^{B/I}(0): rolled about body x by phi = 90 deg - A (A the
launch azimuth), which turns body -z from east to the azimuth, and pitched
about the new body y by theta, the nose tilted toward the azimuth. On the way
the nose tilts toward the azimuth from the start (pitch about the final pitch
axis) while the roll about the body axis runs from 0 to phi:
C(w) = C1((w - 1) phi) C2(w theta) C1(phi) C^{B/I}(0), w a smooth (1 - cos)
profile, so the command has continuous rate. Rolling first and pitching later,
or pitching about the partly rolled axis, would start the velocity off east
of the azimuth (by 6 deg for the latter). The gravity turn holds the pitch plane, the
great circle through the pad at the launch azimuth (fixed in the Earth): y_B along its normal,
x_B along the Earth-relative velocity's part in it, hence zero alpha without wind
(`plane_hold = 0` instead takes y_B along r x V_rel, zero alpha and beta, but neutral in
heading). A blend (slerp) joins the transition's end attitude to it.

The launch azimuth for inclination i from geodetic latitude L is the inertial
azimuth sin(A_i) = cos(i) / cos(L), corrected for the Earth's rotation with the
insertion speed V: tan(A) = (V sin A_i - omega_e R cos L) / (V cos A_i).
"""

from __future__ import annotations

import math

import numpy as np

from ..common.model import Model, ModelError
from ..common.quaternion import dcm_from_quat, quat_from_dcm, quat_from_dcm_rows, rot1, rot2, slerp
from ..vehicle import earth
from .interface import GUIDANCE


def launch_azimuth(inclination: float, latitude: float, orbit_speed: float, radius: float) -> float:
    """Rotating-Earth launch azimuth (rad from north toward east) for a northeast launch."""
    s = math.cos(inclination) / math.cos(latitude)
    if abs(s) > 1.0:
        raise ModelError(f"guidance: inclination {math.degrees(inclination):.3f} deg is below the launch "
                         f"latitude {math.degrees(latitude):.3f} deg")
    a_i = math.asin(s)
    v_eq = earth.OMEGA_EARTH_RAD_S * radius * math.cos(latitude)
    return math.atan2(orbit_speed * math.sin(a_i) - v_eq, orbit_speed * math.cos(a_i))


def smooth(s: float) -> float:
    """0 -> 1 with zero slope at both ends (1 - cos profile)."""
    s = min(1.0, max(0.0, s))
    return 0.5 * (1.0 - math.cos(math.pi * s))


def align(q, ref):
    """q or -q, whichever is nearer ref: the command never jumps between the two. Four floats or an
    array in; q itself, or its negation as four floats. Only the dot product's sign is used, so it is
    summed as plain floats (numpy's per-call cost was most of this at every evaluation)."""
    q0, q1, q2, q3 = q
    r0, r1, r2, r3 = ref
    if q0 * r0 + q1 * r1 + q2 * r2 + q3 * r3 >= 0.0:
        return q
    return (-q0, -q1, -q2, -q3)


class AscentGuidance(Model):
    interface = GUIDANCE

    def _initialize(self, t0: float) -> None:
        self.t0 = t0
        q0 = np.array([self.q1, self.q2, self.q3, self.q4])
        if not abs(float(q0 @ q0) - 1.0) < 1e-6:
            raise ModelError(f"guidance: initial attitude quaternion input has norm {math.sqrt(q0 @ q0):.9g}, not 1")
        self.c0 = dcm_from_quat(q0)
        r0 = np.array([self.r_eci_x, self.r_eci_y, self.r_eci_z])
        # The inputs are the vehicle's lift-off state: one that no vehicle can have means they were
        # never connected (or connected wrongly), and a command computed from it would be wrong.
        radius = float(np.linalg.norm(r0))
        if radius < 0.9 * earth.R_POLAR_FT:
            raise ModelError(f"guidance: the lift-off position input (r_eci_x, r_eci_y, r_eci_z) has |r| = "
                             f"{radius:.6g} ft, inside the Earth; connect the vehicle's position")
        speed = math.hypot(self.v_eci_x, self.v_eci_y, self.v_eci_z)
        if not speed > 0.0:
            raise ModelError("guidance: the lift-off velocity input (v_eci_x, v_eci_y, v_eci_z) is zero; in ECI a "
                             "vehicle on the pad moves with the Earth: connect the vehicle's velocity")
        _, lat = earth.geodetic_altitude(*r0)
        if self.launch_azimuth_override >= 0.0:
            az = self.launch_azimuth_override
        else:
            az = launch_azimuth(self.inclination, lat, self.orbit_speed, float(np.linalg.norm(r0)))
        self.launch_azimuth = az
        self.roll_maneuver = math.pi / 2 - az
        # The pitch plane: the great circle through the pad at the launch azimuth, fixed in the Earth
        # (its normal turns with the Earth in ECI). Its normal is r0 x d, d the horizontal direction
        # of the azimuth: the same sense as r x V_rel of a flight along the azimuth.
        lon = math.atan2(float(r0[1]), float(r0[0]))
        _, east, north = earth.launch_pad_axes(lat, lon)
        n = np.cross(r0, math.cos(az) * north + math.sin(az) * east)
        nn = float(np.linalg.norm(n))
        # no position wired (r0 = 0, an FMU initialised with its start values): no plane to hold, so
        # the gravity turn follows the velocity's own plane, as with plane_hold = 0
        self.plane_normal0 = n / nn if nn > 1e-9 * max(float(np.linalg.norm(r0)), 1.0) else None
        self.q_prev = q0.copy()
        self.q_hold = self._transition(0.0)  # the vertical rise holds this: computed once
        self.q_transition_end = self._transition(1.0)
        self._command(t0)

    def _transition(self, s: float) -> np.ndarray:
        # Pitch about the final pitch axis, so the nose tilts toward the launch azimuth from the
        # start, while the roll about the (tilted) body x axis runs from 0 to the full roll.
        w = smooth(s)
        phi = self.roll_maneuver
        c = rot1((w - 1.0) * phi) @ rot2(w * self.pitch_over) @ rot1(phi) @ self.c0
        return quat_from_dcm(c)

    def _gravity_turn(self, te: float):
        """Body x along V_rel and body y along the pitch plane's normal, in plain float arithmetic:
        this runs at every output evaluation (numpy's per-call cost dominated it).

        plane_hold = 1: the plane is the launch-azimuth great circle, fixed in the Earth, and body x
        is V_rel's part in it (zero alpha; beta is what velocity out of the plane makes). 0: the
        plane is the instantaneous one of r x V_rel (zero alpha and beta), which is neutral in
        heading: it keeps any heading a transient gives the velocity while the vehicle is still
        nearly vertical (docs/decisions.md 30)."""
        rx, ry, rz = self.r_eci_x, self.r_eci_y, self.r_eci_z
        we = earth.OMEGA_EARTH_RAD_S
        vx, vy, vz = self.v_eci_x + we * ry, self.v_eci_y - we * rx, self.v_eci_z
        hold = self.plane_hold and self.plane_normal0 is not None
        if hold:
            c, s = math.cos(we * te), math.sin(we * te)
            n0 = self.plane_normal0
            yx, yy, yz = c * n0[0] - s * n0[1], s * n0[0] + c * n0[1], n0[2]
            vn = vx * yx + vy * yy + vz * yz
            vx, vy, vz = vx - vn * yx, vy - vn * yy, vz - vn * yz
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        if speed < max(self.min_speed_gravity_turn, 1e-6):
            return None
        xx, xy, xz = vx / speed, vy / speed, vz / speed
        if not hold:
            yx, yy, yz = ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx
            ny = math.sqrt(yx * yx + yy * yy + yz * yz)
            if ny < 1e-9 * speed * math.sqrt(rx * rx + ry * ry + rz * rz):
                return None
            yx, yy, yz = yx / ny, yy / ny, yz / ny
        zx, zy, zz = xy * yz - xz * yy, xz * yx - xx * yz, xx * yy - xy * yx
        return quat_from_dcm_rows(xx, xy, xz, yx, yy, yz, zx, zy, zz)

    def _command(self, t: float) -> None:
        te = t - self.t0
        t1 = self.t_vertical
        t2 = t1 + self.t_transition
        t3 = t2 + self.t_blend
        if te < t1:
            phase, qc = 0, self.q_hold
        elif te < t2:
            phase, qc = 1, self._transition((te - t1) / self.t_transition)
        else:
            qg = self._gravity_turn(te)
            if qg is None:
                qg = self.q_prev
            qg = align(qg, self.q_transition_end)
            if te < t3:
                phase, qc = 2, slerp(self.q_transition_end, qg, smooth((te - t2) / self.t_blend))
            else:
                phase, qc = 3, qg
        qc = align(qc, self.q_prev)
        self.q_prev = qc
        self.phase = phase
        self.q1c, self.q2c, self.q3c, self.q4c = map(float, qc)

    def evaluate(self) -> None:
        if self.initialized:
            self._command(self.time)

    def _step(self, t: float, h: float) -> None:
        pass  # stateless between communication points: the command is a function of (t, r, v)
