"""Two readings the dissertation leaves open: Table 3.1's "(F - D)/m" against the body-x gravity and
the net axial acceleration at 60 s, and the mu peak that plain log grids find."""

import numpy as np
import pytest

from aresi_cosim.analysis import linearize as lin
from aresi_cosim.analysis import robust as rb
from aresi_cosim.components.vehicle import earth
from aresi_cosim.components.vehicle.dynamics import Q1, RX


def rotate_into_body(q, v):
    """v (inertial) in body axes, by the quaternion product q* v q with q = (q1, q2, q3, q4), q4 scalar:
    a second way to the DCM of components.common.quaternion."""
    x, y, z, w = q

    def mul(a, b):
        ax, ay, az, aw = a
        bx, by, bz, bw = b
        return (aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz)
    conj = (-x, -y, -z, w)
    return np.array(mul(mul(conj, (*v, 0.0)), q)[:3])


@pytest.fixture(scope="module")
def op():
    from aresi_cosim.orchestrator.aresi.studies.linear import operating_point
    return operating_point(60.0, "rigid")


def test_the_table_31_entry_is_the_body_x_gravity(op):
    got = lin.net_acceleration(op)
    q = op.x[Q1:Q1 + 4] / np.linalg.norm(op.x[Q1:Q1 + 4])
    g = rotate_into_body(q, earth.gravity_eci(*op.x[RX:RX + 3]))
    assert np.allclose(got["g_body"], g, rtol=1e-12, atol=1e-12)
    assert np.linalg.norm(got["g_body"]) == pytest.approx(np.linalg.norm(earth.gravity_eci(*op.x[RX:RX + 3])), rel=1e-12)
    assert got["minus_g_x_body"] == pytest.approx(26.10, rel=0.03)
    # the net axial acceleration from the trajectory is a different number entirely
    info = op.info
    assert got["thrust_minus_drag_over_m"] == pytest.approx(
        (info["f_rkt"][0] - (info["coef"].C_A * info["qbar"] * op.model.s_ref - op.model.aero.base_force(info["h"])))
        / info["mass"], rel=1e-12)
    assert got["thrust_minus_drag_over_m"] > 2 * 26.10


def test_band_above_a_level_of_a_sampled_triangle():
    w = np.linspace(0.0, 2.0, 2001)
    tri = 1.0 - np.abs(w - 1.0)  # peak 1 at w = 1: above 0.5 over exactly 1.0 rad/s
    assert rb.band_above(w, tri, 0.5) == pytest.approx(1.0, abs=1e-9)
    assert rb.band_above(w[::-1], tri[::-1], 0.5) == pytest.approx(1.0, abs=1e-9)  # order does not matter
    assert rb.band_above(w, tri, 1.5) == 0.0


def test_a_plain_grid_peak_is_the_largest_upper_bound_on_it():
    got = rb.coarse_grid_peaks(sizes=(50,))
    w = np.geomspace(0.01, 100.0, 50)
    up = rb.mu_upper(rb.interconnection(w))
    assert got[50] == (float(up.max()), float(w[int(np.argmax(up))]))


def test_the_printed_weight_against_the_envelope_of_its_samples():
    """An independent envelope: the same 50 dispersed plants as python-control transfer functions
    (pitch_plane.rigid_pitch_tf, eq 3.12) evaluated at jw, rather than robust.rigid_response."""
    from aresi_cosim.analysis.pitch_plane import rigid_pitch_tf

    w = np.geomspace(0.01, 100.0, 60)
    got = rb.weight_coverage(w)
    p0 = rb.TABLE_3_1
    g0 = rigid_pitch_tf(p0)(1j * w)
    env = np.max([np.abs(rigid_pitch_tf(rb.dispersed(p0, f))(1j * w) / g0 - 1.0) for f in rb.samples(50, 0)], axis=0)
    mag = np.abs(rb.w_i_printed(1j * w))
    assert got["fraction_below"] == pytest.approx(np.mean(mag < env))
    assert got["worst_ratio"] == pytest.approx(float(np.min(mag / env)), rel=1e-9)
    assert got["fraction_below"] > 0.5 and got["worst_ratio"] < 1.0  # the printed weight does not cover them
