"""A redesign of the two NMP bending filters for a changed derivative gain (section 4.5.1).

Section 4.5.1 raises the derivative gain to gamma Kd (gamma = 4) against roll drift and notes that
"structural filters also need to be adjusted", with flexible-body results "similar to Figures
4.34-4.37", but prints no filter. With 4 Kd the 3.42-3.43 filters leave the flexible loop of 3.41
unstable (bending mode 3 and the short period). The redesign keeps chapter 3's form, two sections
k (s^2 - 2 zeta_z w_z s + w_z^2) / (s^2 + 2 zeta_p w_p s + w_p^2) of unit DC gain with zeros in the
right half-plane, and searches (w_z, zeta_z, w_p, zeta_p) of both for the largest smallest damping
ratio of the closed-loop poles of the PD loop on 3.41 at 60 s (scipy's differential evolution, a
fixed seed, bounds that keep the zeros non-minimum-phase and the poles stable).
"""

from __future__ import annotations

import numpy as np

from aresi_cosim.components.controller.filters import SecondOrderSection

# (w_z rad/s, zeta_z, w_p rad/s, zeta_p) of each section: the search's bounds
BOUNDS = [(2.0, 15.0), (0.05, 0.8), (2.0, 15.0), (0.2, 1.5), (15.0, 40.0), (0.05, 0.8), (15.0, 40.0), (0.05, 1.2)]


def section(wz: float, zeta_z: float, wp: float, zeta_p: float) -> SecondOrderSection:
    """A unit-DC-gain section with zeros at w_z (damping -zeta_z: right half-plane) and poles at w_p."""
    return SecondOrderSection(wp**2 / wz**2, -2.0 * zeta_z * wz, wz**2, 2.0 * zeta_p * wp, wp**2)


def closed_loop_poles(plant, gains, sections) -> np.ndarray:
    """Poles of 1 + (Kp + Kd s) F(s) G(s) = 0, the plant a python-control transfer function."""
    kp, kd = gains
    num = np.polymul([kd, kp], np.asarray(plant.num[0][0], dtype=float))
    den = np.asarray(plant.den[0][0], dtype=float)
    for s in sections:
        num = np.polymul(num, [s.k, s.k * s.b1, s.k * s.b0])
        den = np.polymul(den, [1.0, s.a1, s.a0])
    padded = np.zeros(len(den))
    padded[len(den) - len(num):] = num
    return np.roots(den + padded)


def loop_damping(poles: np.ndarray, slowest: float = 0.5) -> tuple[float, float]:
    """(the smallest damping ratio, the largest real part) of the poles faster than `slowest` rad/s:
    the attitude and bending modes (the slower trajectory modes are the guidance's, not the loop's)."""
    fast = poles[np.abs(poles) > slowest]
    return float((-fast.real / np.abs(fast)).min()), float(fast.real.max())


def design(plant, gains, seed: int = 1) -> dict:
    """The two sections that maximise the loop's smallest damping ratio (to 0.3) on `plant`."""
    from scipy.optimize import differential_evolution

    def cost(x):
        zeta, worst = loop_damping(closed_loop_poles(plant, gains, (section(*x[:4]), section(*x[4:]))))
        return -min(zeta, 0.3) + 20.0 * max(0.0, worst + 0.02)
    r = differential_evolution(cost, BOUNDS, seed=seed, maxiter=400, popsize=25, tol=1e-8, polish=True)
    sections = (section(*r.x[:4]), section(*r.x[4:]))
    zeta, worst = loop_damping(closed_loop_poles(plant, gains, sections))
    return {"x": [float(v) for v in r.x], "sections": sections, "min_damping": zeta, "max_real_part": worst}


# The design for gamma = 4 at 60 s (Table 4.1's Kp, 4 Kd; 3.41 built from Table 3.1), as design()
# gives it (tests/analysis/test_filter_design.py re-derives it); scenario
# roll-drift-gain-adjust-flexible flies it.
GAMMA4_X = (6.1712, 0.05, 4.2584, 1.5, 22.4389, 0.05, 39.9989, 0.2299)
GAMMA4_SECTIONS = (section(*GAMMA4_X[:4]), section(*GAMMA4_X[4:]))
