"""The RCS hardware model: delivered impulse, deadband, minimum impulse, failures, propellant, stuck."""

import pytest

from aresi_cosim.components.rcs.thrusters import PulsedRCS

H = 0.01


def run(cmds, **params):
    """Step the RCS with a command per step; return the torque of each step."""
    r = PulsedRCS(**params)
    r.initialize(0.0)
    out = []
    for k, c in enumerate(cmds):
        r.T_rcs_cmd = c
        r.evaluate()
        out.append(r.T_rcs)
        r.step(k * H, H)
    return r, out


def test_delivered_impulse_equals_commanded_over_a_pulse_train():
    """A varying command over 2 s: each PWM period delivers the impulse of its sampled command."""
    cmds = [20_000.0 if (k // 30) % 2 == 0 else -35_000.0 for k in range(200)]
    r, out = run(cmds)
    delivered = sum(out) * H
    # the command sampled at each period start (every 10 steps), held over the 0.1 s period
    expected = sum(cmds[k] for k in range(0, 200, 10)) * 0.1
    assert delivered == pytest.approx(expected, rel=1e-9)
    assert max(abs(x) for x in out) <= r.t_max_nominal * (1 + 1e-12)


def test_deadband_is_symmetric_and_minimum_impulse_bit():
    _, out = run([400.0] * 10)
    assert all(x == 0.0 for x in out)
    _, out = run([-400.0] * 10)
    assert all(x == 0.0 for x in out)
    r, out = run([1000.0] * 10)  # 1000/59400 of 0.1 s = 1.7 ms < 20 ms: one minimum bit
    assert sum(out) * H == pytest.approx(r.t_max_nominal * 0.02, rel=1e-9)
    r, out = run([-1000.0] * 10)
    assert sum(out) * H == pytest.approx(-r.t_max_nominal * 0.02, rel=1e-9)


def test_failure_switches_at_the_step_where_it_is_due():
    r, out = run([30_000.0] * 100, fail_time=0.5)
    assert any(x != 0.0 for x in out[:50])
    assert all(x == 0.0 for x in out[50:])
    assert r.failed == 1


def test_degraded_authority_limits_the_torque():
    r, out = run([1e6] * 20, authority=0.4)
    assert max(out) == pytest.approx(0.4 * r.t_max_nominal, rel=1e-12)


def test_propellant_accounting():
    """Full on for 1 s with two 3,300 lbf thrusters at Isp 280 s: 2 * 3300 / 280 lb."""
    r, _ = run([1e6] * 100)
    assert r.propellant_used == pytest.approx(2 * 3300.0 / 280.0 * 1.0, rel=1e-9)


def test_stuck_thruster_adds_its_torque():
    r, out = run([0.0] * 100, stuck_thruster=-1, stuck_time=0.3)
    assert all(x == 0.0 for x in out[:30])
    assert all(x == pytest.approx(-3300.0 * 9.0) for x in out[31:])


def test_disturbance_adds_to_the_delivered_torque():
    r = PulsedRCS(T_disturbance=1234.0)
    r.initialize(0.0)
    assert r.T_rcs == 1234.0
