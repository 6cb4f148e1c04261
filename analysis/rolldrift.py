"""The roll-drift linear criterion (4.6-4.13) and the steady oscillation M2 of chapter 5 (5.13-5.14)."""

from __future__ import annotations

import math

import numpy as np

TABLE_4_1 = {"Ixx": 9.2356e5, "I": 2.1860e8, "T": 2.3608e6, "l": 53.0, "Kp": 1.3484, "Kd": 1.5023}
TABLE_5_1 = {"a": 0.9958, "p": 0.005, "Kp_hat": 1.5441, "Kd_hat": 0.8607}


def criterion_B(T: float, l: float, I: float, Kp: float, Kd: float) -> float:
    """B = K Kd^2 / Kp with K = T l / I (4.10)."""
    return (T * l / I) * Kd**2 / Kp


def q4e_critical(B: float) -> float:
    """The smallest stable q4e of 4.11: (-B + sqrt(B^2 + 4)) / 2."""
    return (-B + math.sqrt(B * B + 4.0)) / 2.0


def char_poly_roots(q4e: float, K: float, Kp: float, Kd: float) -> np.ndarray:
    """Roots of 4.7, the characteristic equation of 4.6 at a frozen q4e."""
    return np.roots([1.0, 2 * K * Kd, 2 * q4e * K * Kp + K**2 * Kd**2, 2 * q4e * K**2 * Kp * Kd, K**2 * Kp**2])


def gamma_bound(q4e: float, K: float, Kp: float, Kd: float) -> float:
    """4.34: the derivative-gain factor gamma must exceed sqrt((1 - q4e^2) Kp / (q4e K)) / Kd."""
    return math.sqrt((1 - q4e * q4e) * Kp / (q4e * K)) / Kd


def oscillation_m2(a: float, p: float, Kp_hat: float, Kd_hat: float) -> dict:
    """The constants 5.13 of the steady oscillation M2. The quartic 5.14 is in x = R_hat^2 (its
    coefficients carry p^2 per power of x); R_hat = sqrt(x) of its positive real root."""
    coeffs = [1.0, (3 - 4 * a) * p**2, ((2 * a - 1) * (2 * a - 3) * p**2 + 4 * Kd_hat**2) * p**2,
              ((2 * a - 1) ** 2 * p**2 + 4 * Kd_hat**2) * p**4, -4 * p**4 * Kp_hat**2]
    roots = np.roots(coeffs)
    x = max(r.real for r in roots if abs(r.imag) < 1e-9 * max(1.0, abs(r)) and r.real > 0)
    g = (2 * a - 1) * p**2 - x
    tau = -Kp_hat / math.sqrt((g / (2 * p)) ** 2 + Kd_hat**2)
    return {"c1": Kd_hat * x / (Kp_hat * p), "c4": g * x / (2 * Kp_hat * p**2), "omega": (p**2 + x) / (2 * p),
            "tau": tau, "theta_deg": math.degrees(math.atan(g / (2 * p * Kd_hat))), "R": math.sqrt(x) / abs(tau),
            "R_hat": math.sqrt(x), "quartic_root_x": x}
