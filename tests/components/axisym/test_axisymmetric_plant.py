"""The same flight-controller component driven against the axisymmetric plant (chapters 4.3.3, 5), through
the runs of orchestrator.aresi.studies.axisym:
Table 4.4 (p = 0) and Table 5.3 (p = 0.005 rad/s), original and modified laws, Lyapunov 5.17."""


import numpy as np
import pytest

import math

from aresi_cosim.components.axisym.plant import AxisymmetricBody
from aresi_cosim.components.controller.baseline import BaselineController
from aresi_cosim.components.vehicle.rigid_body import rk4_step
from aresi_cosim.orchestrator.aresi.studies import axisym


def run_case(q0, p0, mode, t_end=200.0, h=0.01):
    """Columns: time, q1..q4, p, q, r, and the controller's lambda (5.15)."""
    r = axisym.run_case(q0, p0, mode, t_end, h)
    return np.column_stack([r[c] for c in ("time", "q1", "q2", "q3", "q4", "p", "q", "r", "lambda")])


def test_the_step_in_floats_is_rk4_over_the_equations_to_the_last_bit():
    """The plant integrates 4.14-4.15 in Python floats; against the generic RK4 over its right-hand
    side with numpy, the state is the same to the last bit, sub-steps and torques included."""
    rng = np.random.default_rng(2)
    for _ in range(40):
        q = rng.normal(size=4)
        plant = AxisymmetricBody(q1_0=q[0], q2_0=q[1], q3_0=q[2], q4_0=q[3], p_0=rng.normal(0.0, 0.01),
                                 max_substep=float(rng.choice([0.01, 0.004])))
        plant.initialize(0.0)
        plant.delta_y_cmd, plant.delta_z_cmd = rng.uniform(-0.2, 0.2, 2)
        plant.T_rcs = float(rng.normal(0.0, 1e4))
        x = plant.x.copy()
        u = (plant.delta_y_cmd, plant.delta_z_cmd, plant.T_rcs)
        n = max(1, math.ceil(0.02 / plant.max_substep - 1e-9))
        for k in range(n):
            x = rk4_step(plant._rhs, k * 0.02 / n, x, 0.02 / n, u)
            x[:4] /= math.sqrt(float(x[:4] @ x[:4]))
        plant.step(0.0, 0.02)
        assert np.array_equal(plant.x, x)


def test_gains_give_table_51():
    p = AxisymmetricBody()
    c = BaselineController()
    assert 2 * p.T_l * c.Kpy / p.I == pytest.approx(1.5441, rel=1e-3)
    assert p.T_l * c.Kdy / p.I == pytest.approx(0.8607, rel=2e-3)
    assert (p.I - p.Ix) / p.I == pytest.approx(0.9958, abs=1e-4)


@pytest.mark.parametrize("case,q0", [(1, (0.0, 0.01, 0.01, 0.9999)), (2, (0.5, 0.01, 0.01, 0.8659)),
                                     (3, (0.85, 0.01, 0.01, 0.5266))])
def test_table_44_cases_converge_to_the_set_M(case, q0):
    """p = 0: every case ends in M (q = r = 0, q2 = q3 = 0, eq 4.20), keeping its q1; case 3
    (q1 = 0.85 > 0.7771, the linearly unstable region) oscillates on the way."""
    x = run_case(q0, 0.0, mode=0, t_end=300.0)
    end = x[-1]
    assert max(abs(end[2]), abs(end[3]), abs(end[6]), abs(end[7])) < 2e-3
    q2 = x[:, 2]
    crossings = np.count_nonzero(np.diff(np.sign(q2[q2 != 0])) != 0)
    if case == 3:
        assert crossings >= 4
        assert np.max(np.abs(q2)) > 5 * abs(q0[1])  # the oscillation grows before it settles
    else:
        assert np.max(np.abs(q2)) < 3 * abs(q0[1]) + 1e-3


@pytest.mark.slow  # a long flight of the body (hundreds of seconds)
def test_table_53_original_law_settles_in_the_steady_oscillation_m2():
    """p = 0.005 rad/s, the original law (Figures 5.10-5.18): the trajectory does not return to M1 but
    circles M2, librating about it: over 200-1500 s |(q2, q3)| averages R = 0.0598 and never falls below
    half of it, |(q, r)| / |(q2, q3)| stays |tau| = 1.3963 and q1 stays near c1 = 0.7768 (Table 5.2)."""
    x = run_case((0.7769, 0.0598, 0.0, 0.6268), 0.005, mode=0, t_end=1500.0, h=0.02)
    tail = x[x[:, 0] >= 200.0]
    rq = np.hypot(tail[:, 2], tail[:, 3])
    rw = np.hypot(tail[:, 6], tail[:, 7])
    assert rq.mean() == pytest.approx(0.0598, rel=0.12)
    assert rq.min() > 0.5 * 0.0598
    np.testing.assert_allclose(rw / rq, 1.3963, rtol=0.02)
    assert np.abs(tail[:, 1] - 0.7768).max() < 0.03


@pytest.mark.slow  # a long flight of the body
def test_table_53_modified_law_drives_the_axis_home_with_a_lyapunov_function():
    """The modified law 5.15 drives q2, q3, q, r to zero, and V of 5.17 never increases."""
    x = run_case((0.7769, 0.0598, 0.0, 0.6268), 0.005, mode=3, t_end=400.0)
    end = x[-1]
    assert max(abs(end[2]), abs(end[3]), abs(end[6]), abs(end[7])) < 1e-3
    khat_p = 1.5441
    lam = x[:, 8]
    v = ((x[:, 6] ** 2 + x[:, 7] ** 2) / (2 * khat_p) + (x[:, 1] - np.sin(lam / 2)) ** 2 + x[:, 2] ** 2
         + x[:, 3] ** 2 + (x[:, 4] - np.cos(lam / 2)) ** 2)
    assert np.all(np.diff(v) <= 1e-9)
    assert v[-1] < 1e-3 * v[0]
