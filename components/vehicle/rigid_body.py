"""Rigid-body rotation (eqs 2.22, A.4) and the fixed-step integrator the vehicle uses."""

from __future__ import annotations

import numpy as np


def body_rate_derivative(inertia: np.ndarray, w, torque, inertia_inv=None):
    """omega_dot from I omega_dot = -omega x (I omega) + T (A.4); body axes, slug-ft^2, rad/s, ft-lbf.
    inertia_inv: I^-1 as a row-major 9-tuple, if known (scalar math: the vehicle's hot path)."""
    p, q, r = w
    if isinstance(inertia, tuple):  # row-major 9-tuple
        i0, i1, i2, i3, i4, i5, i6, i7, i8 = inertia
    else:
        i0, i1, i2, i3, i4, i5, i6, i7, i8 = np.asarray(inertia, dtype=float).ravel().tolist()
    h0 = i0 * p + i1 * q + i2 * r
    h1 = i3 * p + i4 * q + i5 * r
    h2 = i6 * p + i7 * q + i8 * r
    r0 = torque[0] - (q * h2 - r * h1)
    r1 = torque[1] - (r * h0 - p * h2)
    r2 = torque[2] - (p * h1 - q * h0)
    if inertia_inv is None:
        return np.linalg.solve(np.asarray(inertia, dtype=float).reshape(3, 3), (r0, r1, r2))
    a = inertia_inv
    return (a[0] * r0 + a[1] * r1 + a[2] * r2, a[3] * r0 + a[4] * r1 + a[5] * r2,
            a[6] * r0 + a[7] * r1 + a[8] * r2)


def rk4_step(f, t: float, x: np.ndarray, dt: float, *args) -> np.ndarray:
    """One classical Runge-Kutta step of dx/dt = f(t, x, *args)."""
    k1 = f(t, x, *args)
    k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1, *args)
    k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2, *args)
    k4 = f(t + dt, x + dt * k3, *args)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
