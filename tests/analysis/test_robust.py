"""Robust stability (section 3.6): the weights, the M-Delta interconnection, and the mu bounds."""

from __future__ import annotations

import numpy as np
import pytest

from aresi_cosim.analysis import robust as R
from aresi_cosim.analysis.pitch_plane import NMP_FILTERS, TABLE_3_1, TABLE_4_1_GAINS

pytestmark = pytest.mark.slow  # the mu bounds on fine frequency grids


def test_bending_weights_reproduce_3_51_with_the_squared_frequency():
    got = [c for *_, c in R.bending_weights()]
    ref = [(-0.002111, -2.681), (0.003789, 11.31), (-0.01149, -65.53)]
    for (c1, c0), (r1, r0) in zip(got, ref):
        assert c1 == pytest.approx(r1, rel=2e-3) and c0 == pytest.approx(r0, rel=2e-3)


def test_the_fitted_w_i_covers_the_50_samples_and_follows_them():
    w = np.geomspace(0.001, 100.0, 400)
    env = R.relative_errors(w).max(axis=0)
    fit = R.fit_w_i(w, env)
    ratio = np.abs(fit(1j * w)) / env
    assert ratio.min() >= 1.0 - 1e-9  # covers every sample at every grid frequency
    assert ratio.max() < 1.3  # and is not a loose constant
    assert all(z > 0 for z in fit.zeros) and all(p > 0 for p in fit.poles)  # stable, minimum phase
    # the dispersed plants are those of Table 3.4: at high frequency G ~ M_delta / s^2, so the
    # relative error there is |M_delta,k / M_delta - 1| <= 1.1 * 1.05 / 0.95 - 1 = 0.216
    assert 0.10 < env[-1] <= 0.2158


def _perturbed_loop(s, delta):
    """1 + K G_p computed straight from the uncertain plant of 3.44 and 3.50 (no M involved)."""
    kp, kd = TABLE_4_1_GAINS
    k = kp + kd * s
    for sec in NMP_FILTERS:
        k = k * sec.k * (s**2 + sec.b1 * s + sec.b0) / (s**2 + sec.a1 * s + sec.a0)
    gr = R.rigid_response(TABLE_3_1, s)
    gp = gr * (1 + R.w_i_printed(s) * delta[0])
    prod = 1.0
    g_nom = gr
    for (g, wi, z, (c1, c0)), d in zip(R.bending_weights(), delta[1:]):
        gi = g / (s**2 + 2 * z * wi * s + wi**2)
        wgt = c1 * s + c0
        gp = gp + gi / (1 + gi * wgt * d)
        prod *= 1 + d * wgt * gi
        g_nom = g_nom + gi
    return 1 + k * gp, 1 + k * g_nom, prod


@pytest.mark.parametrize("w", [0.05, 0.6, 3.0, 9.0, 21.96, 45.0])
def test_the_interconnection_satisfies_the_determinant_identity(w):
    """det(I - M Delta) = (1 + K G_p) / (1 + K G) * prod_i (1 + delta_i W_i G_i): the identity of an
    LFT, with the right side computed from the perturbed plant directly."""
    rng = np.random.default_rng(int(w * 100))
    s = 1j * w
    m = R.interconnection(np.array([w]))[0]
    for _ in range(5):
        d = [np.exp(1j * rng.uniform(0, 2 * np.pi)) * rng.uniform(0, 1)] + list(rng.uniform(-1, 1, 3))
        lhs = np.linalg.det(np.eye(4) - m @ np.diag(d))
        cl_p, cl, prod = _perturbed_loop(s, d)
        assert lhs == pytest.approx(cl_p / cl * prod, rel=1e-9, abs=1e-12)


@pytest.fixture(scope="module")
def mu():
    """The analysis on its default grid, the one `aresi validate` reports (computed once per session)."""
    from aresi_cosim.orchestrator.aresi.studies.mu import mu_bounds
    return mu_bounds()


def test_lower_bound_never_above_the_upper_and_they_meet_at_the_peak(mu):
    assert np.all(mu["lower"] <= mu["upper"] * (1 + 1e-6))
    assert mu["peak_lower"] == pytest.approx(mu["peak_upper"], rel=1e-6)


def test_mu_peaks_above_one_near_22_rad_s_and_a_destabilising_delta_proves_it(mu):
    """The reference reports 0.8858; with its stated gains, filters and weights the peak is above 1
    (DESIGN.md). A Delta of norm 1/mu making I - M Delta singular is the independent proof."""
    assert 1.0 < mu["peak_upper"] < 1.05 and 21.5 < mu["w_peak_upper"] < 22.5
    w = mu["w_peak_upper"]
    bound, delta = R.mu_lower(R.interconnection(np.array([w]))[0], reals=np.linspace(-1, 1, 5), return_delta=True)
    assert bound > 1.0
    assert abs(delta[0, 0]) == pytest.approx(1.0) and all(abs(delta[i, i]) <= 1.0 for i in (1, 2, 3))
    cl_p, _, _ = _perturbed_loop(1j * w, np.diag(delta) / bound)
    assert abs(cl_p) < 1e-6  # 1 + K G_p = 0 at s = j w: a closed-loop pole on the imaginary axis


def test_exact_bending_shifts_keep_the_loop_stable_where_3_48_as_written_does_not():
    """The polynomial loop of exact_frequency_shifts is python-control's closed loop (checked at a shifted
    point); with every frequency moved exactly +-10 % the filtered PD loop stays stable, while the shifts
    of 3.48 as written (a squared frequency of w^2 (1 + 0.21 Delta), 11.1 % down at -1) destabilise it at
    the vertex (-1, +1, -1), with a pole near 21.9 rad/s."""
    import control as ct

    from aresi_cosim.analysis import pitch_plane as pp
    from aresi_cosim.analysis import robust as rb
    f = [0.9, 1.1, 0.95]
    ours = np.sort_complex(rb._poly_loop_poles(pp.TABLE_3_1, f, f, ki=0.1))
    plant = pp.rigid_pitch_tf() + pp.flex_tf(pp.TABLE_3_1.Tc, omega_scale=f)
    theirs = np.sort_complex(ct.poles(ct.feedback(pp.loop_tf(plant, filters=True, ki=0.1), 1)))
    np.testing.assert_allclose(ours, theirs, rtol=1e-7, atol=1e-9)
    r = rb.exact_frequency_shifts(n=5, rigid_samples=5)
    assert r["exact_worst_real_part_1_s"] < -0.05
    assert r["as_written_worst_real_part_1_s"] > 0 and r["as_written_worst_at"] == [-1.0, 1.0, -1.0]
    assert 21.0 < r["as_written_worst_rad_s"] < 23.0
    assert r["as_written_frequency_drop_at_minus_1"] == pytest.approx(1 - np.sqrt(0.79))


def test_the_batched_lower_bound_is_the_per_frequency_one_to_the_last_bit():
    """mu_lower_many searches every frequency at once, each bisection with its own bracket: the same
    bound as one frequency at a time, whatever the batch (chunks of 7 here, of 64 by default)."""
    w = np.concatenate([np.geomspace(0.05, 80.0, 30), np.linspace(21.6, 22.4, 10)])
    m = R.interconnection(w)
    one_by_one = np.array([R.mu_lower(mk) for mk in m])
    assert np.array_equal(R.mu_lower_many(m), one_by_one)
    assert np.array_equal(R.mu_lower_many(m, chunk=7), one_by_one)
    assert one_by_one.max() > 1.0  # the peak near 22 rad/s, found by the batched search too


def _solved_grid(md, b, kk):
    """k |h(k)| - 1 by a 4 x 4 solve at every grid point, as the lower bound's search once computed it."""
    a = np.eye(4) - kk[None, :, None, None] * md[:, None, :, :]
    h = np.linalg.solve(a, np.broadcast_to(b[:, None, :, None], a.shape[:-1] + (1,)))[..., 0, 0]
    return kk * np.abs(h) - 1.0


@pytest.mark.parametrize("loop", [{}, {"ki": 0.1}, {"loop_scale": 0.9}])
def test_the_lower_bounds_grid_has_the_signs_of_a_solve_at_every_point(loop):
    """The search reads only where k |h(k)| - 1 changes sign on its grid; the eigen-decomposition that
    computes it must give the solve's sign at every point and vertex, interior reals included, over
    the frequencies of a mu analysis (a log grid and the peak's neighbourhood)."""
    w = np.concatenate([np.geomspace(0.01, 100.0, 120), np.linspace(21.0, 23.0, 40)])
    m = R.interconnection(w, **loop)
    kk = np.geomspace(0.05, 50.0, 600)
    b = m[:, :, 0]
    crossings = 0
    for d in [(1, 1, 1), (-1, 1, -1), (1, -1, -1), (-1, -1, -1), (0.5, 0.0, -0.5), (0.0, 0.0, 0.0)]:
        md = m @ np.diag([0.0, *d])
        fast, solved = R._grid_signs(md, b, kk), _solved_grid(md, b, kk)
        assert np.array_equal(fast < 0, solved < 0), d
        np.testing.assert_allclose(fast, solved, rtol=1e-9, atol=1e-9)
        crossings += int(np.sum((solved[:, :-1] < 0) & (solved[:, 1:] >= 0)))
    assert crossings > 100  # the search has roots to find on this grid


def test_a_defective_matrix_falls_back_to_the_solve():
    """A Jordan block has no eigenvector basis: the grid is then solved, point by point, as before."""
    md = np.zeros((1, 4, 4), dtype=complex)
    md[0, 1, 1] = md[0, 2, 2] = 0.5
    md[0, 1, 2] = 1.0
    md[0, 0, 1] = md[0, 0, 2] = 0.3
    b = np.array([[0.2, 0.1, 1.0, 0.0]], dtype=complex)
    kk = np.geomspace(0.05, 50.0, 600)
    assert np.array_equal(R._grid_signs(md, b, kk), _solved_grid(md, b, kk))
