"""Rigid-body rotation (eqs 2.22, A.4) and the fixed-step integrator the vehicle uses."""

from __future__ import annotations

import numpy as np


def body_rate_derivative(inertia: np.ndarray, w, torque) -> np.ndarray:
    """omega_dot from I omega_dot = -omega x (I omega) + T (A.4); body axes, slug-ft^2, rad/s, ft-lbf."""
    p, q, r = w
    h = inertia @ (p, q, r)
    rhs = (torque[0] - (q * h[2] - r * h[1]),
           torque[1] - (r * h[0] - p * h[2]),
           torque[2] - (p * h[1] - q * h[0]))
    return np.linalg.solve(inertia, rhs)


def rk4_step(f, t: float, x: np.ndarray, dt: float, *args) -> np.ndarray:
    """One classical Runge-Kutta step of dx/dt = f(t, x, *args)."""
    k1 = f(t, x, *args)
    k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1, *args)
    k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2, *args)
    k4 = f(t + dt, x + dt * k3, *args)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
