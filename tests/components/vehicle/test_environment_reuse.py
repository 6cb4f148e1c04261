"""The vehicle keeps what depends on time, position, velocity and attitude from its last derivative
evaluation: reused, the derivatives are those computed afresh to the last bit, for any gimbal, rates,
command or roll torque; a different state is computed afresh."""

import numpy as np

from aresi_cosim.components.vehicle.dynamics import DY, DZ, RX, VX, WP, VehicleDynamics


def fresh(model, t, x, u):
    model._env_key = None
    return model.derivatives(t, x, u)


def test_reused_environment_gives_the_fresh_derivatives():
    model = VehicleDynamics()
    model.initialize(0.0)
    for k in range(3000):  # 30 s into the ascent, where aerodynamics and thrust both act
        model.step(k * 0.01, 0.01)
    rng = np.random.default_rng(3)
    t = 30.0
    for _ in range(20):
        x = model.x.copy()
        x[WP:WP + 3] += rng.normal(0.0, 0.02, 3)
        x[DY], x[DZ] = rng.uniform(-0.1, 0.1, 2)
        u = tuple(rng.uniform(-0.1, 0.1, 2)) + (float(rng.normal(0.0, 1e4)),)
        model.derivatives(t, model.x, (0.0, 0.0, 0.0))  # leaves the environment of this time and state
        reused = model.derivatives(t, x, u)
        assert np.array_equal(reused, fresh(model, t, x, u))
    moved = model.x.copy()
    moved[RX] += 1000.0
    moved[VX] += 50.0
    model.derivatives(t, model.x, (0.0, 0.0, 0.0))
    assert np.array_equal(model.derivatives(t, moved, (0.0, 0.0, 0.0)), fresh(model, t, moved, (0.0, 0.0, 0.0)))
    assert not np.array_equal(model.derivatives(t, moved, (0.0, 0.0, 0.0)),
                              model.derivatives(t, model.x, (0.0, 0.0, 0.0)))
