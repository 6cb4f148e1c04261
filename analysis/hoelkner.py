"""Hoelkner's principles for the rigid pitch plane (3.16-3.34): full-state feedback
delta = -K1 theta - K2 theta_dot - K3 alpha on the model 3.11, the wind-to-drift transfer function
3.17-3.23, the steady drift 3.24-3.27, the drift-minimum condition 3.28, the load-minimum choice
K1 = 0 and its instability 3.33, and LQR gains 3.34.

The state of 3.11 is (theta, theta_dot, Z_dot); alpha = theta + Z_dot / V + alpha_w.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from .pitch_plane import TABLE_3_1, PitchParameters


def model_3_11(p: PitchParameters = TABLE_3_1):
    """A, B (delta), E (alpha_w) of 3.11 with F - D = m (F-D)/m of Table 3.1."""
    m, v = p.m, p.V
    fd = p.F_minus_D_over_m * m
    a = np.array([[0.0, 1.0, 0.0],
                  [p.M_alpha, 0.0, p.M_alpha / v],
                  [-(fd + p.N_alpha) / m, 0.0, -p.N_alpha / (m * v)]])
    b = np.array([0.0, p.M_delta, p.Tc / m])
    e = np.array([0.0, p.M_alpha, -p.N_alpha / m])
    return a, b, e


def closed_loop(k, p: PitchParameters = TABLE_3_1):
    """State space of 3.11 under 3.16, input alpha_w, outputs (Z_dot / V, alpha, delta)."""
    k1, k2, k3 = k
    a, b, e = model_3_11(p)
    kx = np.array([k1 + k3, k2, k3 / p.V])  # delta = -kx x - K3 alpha_w
    acl = a - np.outer(b, kx)
    ecl = e - b * k3
    c = np.array([[0.0, 0.0, 1.0 / p.V], [1.0, 0.0, 1.0 / p.V], -kx])
    d = np.array([[0.0], [1.0], [-k3]])
    return ct.ss(acl, ecl[:, None], c, d)


@dataclass(frozen=True)
class DriftTF:
    """Z_dot / (V alpha_w) = -(A2 s^2 + A1 s + A0) / (s^3 + B2 s^2 + B1 s + B0), 3.17-3.23."""
    A2: float
    A1: float
    A0: float
    B2: float
    B1: float
    B0: float

    def tf(self):
        return ct.tf([-self.A2, -self.A1, -self.A0], [1.0, self.B2, self.B1, self.B0])


def drift_tf(k, p: PitchParameters = TABLE_3_1) -> DriftTF:
    k1, k2, k3 = k
    mv = p.m * p.V
    fd = p.F_minus_D_over_m * p.m
    rel = p.M_alpha + p.M_delta * p.N_alpha / p.Tc
    b2 = p.M_delta * k2 + p.Tc / mv * (k3 + p.N_alpha / p.Tc)
    b1 = p.M_delta * (k1 + k3) - p.M_alpha + k2 * p.Tc / mv * rel
    b0 = p.Tc * k1 / mv * rel - fd / mv * (p.M_delta * k3 - p.M_alpha)
    a2 = p.Tc / mv * (k3 + p.N_alpha / p.Tc)
    a1 = k2 * p.Tc / mv * rel
    return DriftTF(a2, a1, b0, b2, b1, b0)


def steady_drift_ratio(k, p: PitchParameters = TABLE_3_1) -> float:
    """Z_dot_ss / V_w for a step wind: -A0/B0 = -1 when B0 != 0 (3.24), -A1/B1 when B0 = 0 (3.25)."""
    d = drift_tf(k, p)
    if abs(d.B0) > 1e-12 * max(1.0, abs(d.B1)):
        return -d.A0 / d.B0
    return -d.A1 / d.B1


def drift_minimum_k3(k1: float, p: PitchParameters = TABLE_3_1) -> float:
    """K3 with B0 = 0 (3.20), the drift-minimum condition 3.28 solved for K3."""
    fd = p.F_minus_D_over_m * p.m
    rel = p.M_alpha + p.M_delta * p.N_alpha / p.Tc
    return (p.Tc * k1 * rel / fd + p.M_alpha) / p.M_delta


def drift_minimum_ratio_328(k1: float, k3: float, p: PitchParameters = TABLE_3_1) -> tuple[float, float]:
    """Both sides of 3.28: (M_delta K3 - M_alpha) / (M_delta K1) and N_alpha / (F - D) (1 + x_cp / x_cg),
    with x_cp / x_cg = Tc M_alpha / (M_delta N_alpha) from 3.7-3.8."""
    fd = p.F_minus_D_over_m * p.m
    return ((p.M_delta * k3 - p.M_alpha) / (p.M_delta * k1),
            p.N_alpha / fd * (1.0 + p.Tc * p.M_alpha / (p.M_delta * p.N_alpha)))


def c_326(k, p: PitchParameters = TABLE_3_1) -> float:
    """C of 3.26 as printed."""
    k1, k2, k3 = k
    return p.m * p.V * (p.M_delta * (k1 + k3) - p.M_alpha) / (p.M_alpha * k2 * p.Tc + p.M_delta * p.N_alpha / p.Tc)


def lqr_gains(q=(1.0, 1.0, 1.0), p: PitchParameters = TABLE_3_1):
    """K = (K1, K2, K3) minimising the integral of x'Qx + delta^2 with x = (theta, theta_dot, alpha), 3.34
    (alpha_w = 0: alpha = theta + Z_dot / V)."""
    a, b, _ = model_3_11(p)
    t = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 1.0 / p.V]])  # (theta, thd, alpha) = T x
    ti = np.linalg.inv(t)
    az, bz = t @ a @ ti, t @ b
    k, _, _ = ct.lqr(az, bz[:, None], np.diag(q), np.array([[1.0]]))
    return tuple(float(v) for v in np.ravel(k)), az, bz


def analyze(out_dir) -> list:
    """`aresi analyze hoelkner`: hoelkner.json and hoelkner.png (drift and alpha after a step wind for the
    Table 4.1 PD gains, with alpha feedback, the drift-minimum K3 and LQR gains)."""
    import json
    from pathlib import Path

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .pitch_plane import TABLE_4_1_GAINS

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    kp, kd = TABLE_4_1_GAINS
    k_lqr, _, _ = lqr_gains()
    cases = {"PD (Table 4.1), K3 = 0": (kp, kd, 0.0), "PD + alpha feedback K3 = 0.5": (kp, kd, 0.5),
             "drift-minimum K3 (3.28)": (kp, kd, drift_minimum_k3(kp)), "LQR, Q = I (3.34)": k_lqr,
             "load-minimum K1 = 0 (3.33)": (0.0, kd, 0.5)}
    t = np.linspace(0.0, 60.0, 6001)
    summary = {}
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for name, k in cases.items():
        sys = closed_loop(k)
        poles = np.linalg.eigvals(sys.A)
        _, y = ct.step_response(sys, t)
        y = np.squeeze(y)
        summary[name] = {"K1_K2_K3": list(map(float, k)), "closed_loop_poles": [[float(p.real), float(p.imag)] for p in poles],
                         "stable": bool(np.all(poles.real < 0)), "steady_drift_ratio": steady_drift_ratio(k),
                         "drift_tf": drift_tf(k).__dict__}
        a1.plot(t, y[0], label=name)
        a2.plot(t, y[1])
    a1.set_ylim(-2, 0.5)
    a1.set_ylabel("drift Z_dot / V_w (-)")
    a2.set_ylim(-0.5, 2.0)
    a2.set_ylabel("alpha / alpha_w (-)")
    a2.set_xlabel("time after a step wind (s)")
    a1.set_title("Hoelkner's principles at t = 60 s (Table 3.1): response to a step wind", fontsize=10)
    a1.legend(fontsize=7)
    for a in (a1, a2):
        a.grid(True, lw=0.3)
    fig.tight_layout()
    png = out_dir / "hoelkner.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    (out_dir / "hoelkner.json").write_text(json.dumps(summary, indent=2) + "\n")
    return [out_dir / "hoelkner.json", png]
