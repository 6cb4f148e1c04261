"""The flex component's data give the flexible pitch transfer function 3.41, the instability of bending
modes 1 and 3 without filters and stability with 3.42-3.43 (Table 4.1 gains); margins computed."""

import numpy as np
import pytest

from aresi_cosim.analysis.pitch_plane import (TABLE_3_1, all_margins, closed_loop_poles, flex_tf, loop_tf, rigid_pitch_tf)


def zpk(tf):
    num = np.asarray(tf.num[0][0], dtype=float)
    den = np.asarray(tf.den[0][0], dtype=float)
    num = np.trim_zeros(num, "f")
    return np.roots(num), np.roots(den), num[0] / den[0]


def assert_roots_match(found, expected, rel, printed_abs=0.0):
    """Each expected root has a distinct found root within rel (relative) or, for values printed with
    few digits such as 3.41's 0.019, within printed_abs (half a unit of the last printed digit)."""
    found = list(found)
    for e in expected:
        k = int(np.argmin([abs(f - e) for f in found]))
        assert abs(found[k] - e) <= max(rel * abs(e), printed_abs), f"root {e}: nearest found {found[k]}"
        found.pop(k)


def test_rigid_tf_335():
    """3.35 from Table 3.1: poles -0.6330, 0.6005, 0.01942 and zero -0.04309 (3 digits), gain 0.5726."""
    z, p, k = zpk(rigid_pitch_tf())
    assert_roots_match(p, [-0.6330, 0.6005, 0.01942], 2e-3)
    assert_roots_match(z, [-0.04309], 2e-3)
    assert k == pytest.approx(0.5726, rel=1e-4)


def test_flexible_pitch_tf_341():
    """3.41: gain -0.9036, zeros -0.041, -3.68, 3.75 and the roots of s^2 - 35 s + 510 and
    s^2 + 35 s + 512; poles of 3.41. Each within 2 %."""
    g = rigid_pitch_tf() + flex_tf(TABLE_3_1.Tc, "pitch")
    z, p, k = zpk(g)
    assert k == pytest.approx(-0.9036, rel=0.02)
    expected_zeros = [-0.041, -3.68, 3.75, *np.roots([1, -35, 510]), *np.roots([1, 35, 512])]
    assert len(z) == len(expected_zeros)
    assert_roots_match(z, expected_zeros, 0.02)
    expected_poles = [-0.63, 0.019, 0.60, *np.roots([1, 0.06, 36.56]), *np.roots([1, 0.14, 202.2]),
                      *np.roots([1, 0.27, 738])]
    assert_roots_match(p, expected_poles, 0.02, printed_abs=0.0005)


def unstable_modes(poles):
    return sorted(round(p.imag, 1) for p in poles if p.real > 0 and p.imag > 1.0)


def test_pd_without_filters_destabilises_modes_1_and_3():
    """Root locus of Figure 3.9 at the nominal gain: the unstable closed-loop poles sit near the first
    (6 rad/s) and third (27 rad/s) bending modes; mode 2 stays stable."""
    g = rigid_pitch_tf() + flex_tf(TABLE_3_1.Tc, "pitch")
    bad = unstable_modes(closed_loop_poles(loop_tf(g, filters=False)))
    assert len(bad) == 2
    assert 4.0 < bad[0] < 8.0 and 24.0 < bad[1] < 30.0


def test_nmp_filters_stabilise_every_pole_and_margins_are_reported():
    """With F1 and F3 every closed-loop pole is stable. The margins are computed, not assumed: the
    rigid-body low-frequency gain margin is about -5.4 dB and the phase margin about 23 deg, short
    of the +-6 dB / 30 deg that section 3.5 states (DESIGN.md)."""
    g = rigid_pitch_tf() + flex_tf(TABLE_3_1.Tc, "pitch")
    loop = loop_tf(g, filters=True)
    assert max(closed_loop_poles(loop).real) < 0
    m = all_margins(loop)
    low_gm = m["gain_margins_db"][int(np.argmin(m["phase_crossover_rad_s"]))]
    assert low_gm == pytest.approx(-5.4, abs=0.3)
    pm_rigid = m["phase_margins_deg"][int(np.argmin(m["gain_crossover_rad_s"]))]
    assert pm_rigid == pytest.approx(23.1, abs=1.0)


def test_yaw_plane_signs():
    """With the full-precision 2.60-2.61 the yaw loop equals the pitch loop and is stable with the
    filters; with the rounded signs of 3.36-3.37 or Table 3.3 it is unstable (docs: bending_modes.toml)."""
    from aresi_cosim.analysis.pitch_plane import bending_modes
    _, phi_p, psi_p, _ = bending_modes("pitch")
    _, phi_y, psi_y, _ = bending_modes("yaw")
    np.testing.assert_allclose(-psi_y * phi_y, psi_p * phi_p, rtol=1e-3)
    yaw = rigid_pitch_tf() + flex_tf(TABLE_3_1.Tc, "yaw")
    assert max(closed_loop_poles(loop_tf(yaw)).real) < 0
    for which in ("eq337", "table33"):
        rounded = rigid_pitch_tf() + flex_tf(TABLE_3_1.Tc, "yaw", signs=which)
        assert max(closed_loop_poles(loop_tf(rounded)).real) > 0
