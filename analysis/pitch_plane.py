"""Pitch-plane transfer functions at a flight condition: rigid (3.11-3.15, 3.35) and flexible
(3.38-3.41), the PD(+filters) loop, its closed-loop poles, margins and impulse responses.

The bending data come from the flex component's own data file (components/flex/data), the rigid
parameters from Table 3.1 (or from our own trajectory).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import control as ct
import numpy as np

from aresi_cosim.components.controller.filters import NMP_FILTERS
from aresi_cosim.components.flex.modes import load_modes


@dataclass(frozen=True)
class PitchParameters:
    """Table 3.1 (t = 60 s)."""

    Iy: float = 2.186e8  # slug ft^2
    m: float = 38_901.0  # slug
    Tc: float = 2.361e6  # lbf
    V: float = 1347.0  # ft/s
    F_minus_D_over_m: float = 26.10  # ft/s^2
    N_alpha: float = 686_819.0  # lbf/rad
    M_alpha: float = 0.3807  # 1/s^2
    M_delta: float = 0.5726  # 1/s^2


TABLE_3_1 = PitchParameters()
TABLE_4_1_GAINS = (1.3484, 1.5023)  # Kp (rad/rad), Kd (rad s/rad), pitch and yaw


def flown_pitch_integral_gain() -> float:
    """Kiy of the controller as every flight runs it (1/s; docs/decisions.md 3): the chapter-3
    analyses use the PD law alone, the flights add this integral of the pitch error."""
    from aresi_cosim.components.controller.interface import CONTROLLER
    return float(CONTROLLER.by_name["Kiy"].start)
# The roots eq 3.41 prints for the flexible pitch transfer function at 60 s (rigid part 3.35 and three
# bending modes), as quadratic factors where the text gives them so
EQ_3_41_ZEROS = [-0.041, -3.68, 3.75, *np.roots([1, -35, 510]), *np.roots([1, 35, 512])]
EQ_3_41_POLES = [-0.63, 0.019, 0.60, *np.roots([1, 0.06, 36.56]), *np.roots([1, 0.14, 202.2]), *np.roots([1, 0.27, 738])]
EQ_3_41_GAIN = -0.9036
S = ct.tf("s")


def rigid_pitch_tf(p: PitchParameters = TABLE_3_1) -> ct.TransferFunction:
    """theta(s)/delta(s) of eq 3.12 with the denominator 3.15."""
    a = p.N_alpha / (p.m * p.V)
    num = p.M_delta * (S + a) + p.M_alpha * p.Tc / (p.m * p.V)
    den = S**3 + a * S**2 - p.M_alpha * S + p.M_alpha * p.F_minus_D_over_m / p.V
    return num / den


@functools.lru_cache(maxsize=1)
def _modes():
    # parsed once: the exact-shift grid of the mu analysis builds a thousand loops, each asking again
    return load_modes()


def bending_modes(plane: str = "pitch"):
    """(frequency rad/s, Phi, Psi) of the three modes of a plane, from the flex component's data:
    pitch modes are driven by F_z (Phi row z) and sensed in pitch (Psi row y); yaw by F_y and yaw.
    The arrays are copies (indexed by a list): the data read once stays as read."""
    d = _modes()
    idx = [i for i, pl in enumerate(d.plane) if pl == plane]
    force_row, sense_row = (2, 1) if plane == "pitch" else (1, 2)
    return d.frequency[idx], d.phi[force_row, idx], d.psi[sense_row, idx], d.zeta


def flex_tf(thrust: float, plane: str = "pitch", omega_scale=(1.0, 1.0, 1.0), signs: str = "full"):
    """G_flex of 3.39: sum Psi_i Phi_i T / (s^2 + 2 zeta w_i s + w_i^2), for a delta_y (pitch) or
    delta_z (yaw) gimbal input. For yaw, F_y = -T delta_z, hence the minus sign."""
    w, phi, psi, zeta = bending_modes(plane)
    if plane == "yaw" and signs != "full":
        phi, psi = rounded_yaw_signs(signs)
    gain = 1.0 if plane == "pitch" else -1.0
    g = 0 * S
    for wi, ph, ps, k in zip(w, phi, psi, omega_scale):
        wk = wi * k
        g = g + gain * ps * ph * thrust / (S**2 + 2 * zeta * wk * S + wk**2)
    return g


def rounded_yaw_signs(which: str):
    """The yaw Phi and Psi as printed in 3.36-3.37 ('eq337') or in Table 3.3 ('table33')."""
    phi = np.array([0.006281, 0.006259, -0.007673])
    psi = np.array([0.1932e-3, 0.2540e-3, -0.1305e-3 if which == "eq337" else 0.1305e-3])
    return phi, psi


def nmp_filter_tf() -> ct.TransferFunction:
    f = 1
    for sec in NMP_FILTERS:
        f = f * sec.k * (S**2 + sec.b1 * S + sec.b0) / (S**2 + sec.a1 * S + sec.a0)
    return f


def loop_tf(plant, gains=TABLE_4_1_GAINS, filters: bool = True, ki: float = 0.0):
    """Open loop L = (Kp + Ki/s + Kd s) F(s) G(s): the law acts on the measured error and rate; ki = 0
    is the dissertation's PD loop, ki = flown_pitch_integral_gain() the loop every flight runs."""
    kp, kd = gains
    c = kp + kd * S + (ki / S if ki else 0)
    return c * (nmp_filter_tf() if filters else 1) * plant


def closed_loop_poles(loop) -> np.ndarray:
    num = np.asarray(loop.num[0][0], dtype=float)
    den = np.asarray(loop.den[0][0], dtype=float)
    n = np.zeros(len(den))
    n[len(den) - len(num):] = num
    return np.roots(den + n)


def all_margins(loop) -> dict:
    """Every gain-margin and phase-margin crossover of the loop (dB, deg, rad/s)."""
    gm, pm, _, wpc, wgc, _ = ct.stability_margins(loop, returnall=True)
    gm = np.atleast_1d(gm)
    return {
        "gain_margins_db": [float(20 * np.log10(g)) for g in gm],
        "phase_crossover_rad_s": [float(w) for w in np.atleast_1d(wpc)],
        "phase_margins_deg": [float(v) for v in np.atleast_1d(pm)],
        "gain_crossover_rad_s": [float(w) for w in np.atleast_1d(wgc)],
    }


def impulse_responses(plant, gains=TABLE_4_1_GAINS, t_end: float = 20.0, n: int = 4001):
    """Closed-loop responses of theta and delta to a unit impulse of the gimbal input disturbance,
    with and without the filters (Figures 3.11-3.12)."""
    t = np.linspace(0.0, t_end, n)
    kp, kd = gains
    out = {}
    for filt in (False, True):
        k = (kp + kd * S) * (nmp_filter_tf() if filt else 1)
        theta_tf = ct.feedback(plant, k)
        delta_tf = -k * theta_tf
        _, th = ct.impulse_response(theta_tf, t)
        _, de = ct.impulse_response(delta_tf, t)
        out["with_filters" if filt else "without_filters"] = (th, de)
    return t, out
