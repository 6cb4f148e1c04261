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


def arc_stability(n: int = 1441, table: dict | None = None):
    """(q1, q4, largest real part of 4.7) around the circle of M in the q1-q4 plane (Figure 4.11), at
    the Table 4.1 point unless `table` gives T, l, I, Kp, Kd: 4.6 frozen at each q4e, whatever its sign."""
    t = table or TABLE_4_1
    k = t["T"] * t["l"] / t["I"]
    th = np.linspace(0, 2 * np.pi, n)
    q1, q4 = np.cos(th), np.sin(th)
    worst = np.array([max(char_poly_roots(x, k, t["Kp"], t["Kd"]).real) for x in q4])
    return q1, q4, worst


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


# Table 4.3: (theta1e deg, aerodynamic disturbance)
TABLE_4_3 = {1: (30.0, False), 2: (80.0, False), 3: (80.0, True)}


def e7_matrices(q1e: float, q4e: float, aero: bool, u0: float, g_x: float, z_w: float, y_v: float, m_alpha: float,
                m_beta: float, m_delta: float, t_over_m: float):
    """A, B of E.7 (states v, w, q, r, q2e, q3e; inputs delta_y, delta_z). Without aerodynamics the
    attitude part is 4.6 with K = M_delta. The rows follow E.1-E.6 with theta = 2 q2e, psi = 2 q3e; E.7
    prints +2 g_x in the w row where E.2 writes -g_x theta: a body pitch-up by theta turns gravity
    g_x (along body x) into +g_x theta along body z, so E.7's sign is the right one. The r row (E.4),
    missing from the printed matrix, is M_beta beta; z_w = C_N_alpha Q S / (m u0), y_v = C_Y_beta Q S /
    (m u0)."""
    a = np.zeros((6, 6))
    on = 1.0 if aero else 0.0
    a[0] = [on * y_v, 0, 0, -u0, 0, -2 * g_x]
    a[1] = [0, -on * z_w, u0, 0, 2 * g_x, 0]
    a[2] = [0, on * m_alpha / u0, 0, 0, 0, 0]
    a[3] = [on * m_beta / u0, 0, 0, 0, 0, 0]
    a[4] = [0, 0, q4e / 2, -q1e / 2, 0, 0]
    a[5] = [0, 0, q1e / 2, q4e / 2, 0, 0]
    b = np.array([[0, -t_over_m], [t_over_m, 0], [m_delta, 0], [0, m_delta], [0, 0], [0, 0]], dtype=float)
    return a, b


def table43_loci(params: dict, gains=np.logspace(-2, 1, 300), kp: float = 1.3484, kd: float = 1.5023,
                 gamma: float = 1.0, gamma_yaw: float | None = None) -> dict:
    """Closed-loop poles of E.7 under delta_y = -k (Kp 2 q2e + gamma Kd q), delta_z = -k (Kp 2 q3e +
    gamma_yaw Kd r) for each Table 4.3 case and loop gain factor k; the largest real part at k = 1 and the
    stable k-range. gamma is the derivative-gain factor of 4.30; gamma_yaw, the yaw channel's, is gamma
    unless given (Figure 4.33 is case 3 with gamma = 4 in the pitch channel only: gamma_yaw = 1)."""
    gamma_yaw = gamma if gamma_yaw is None else gamma_yaw
    out = {}
    kmat = np.zeros((2, 6))
    kmat[0, 2], kmat[0, 4] = gamma * kd, 2 * kp
    kmat[1, 3], kmat[1, 5] = gamma_yaw * kd, 2 * kp
    for case, (th1, aero) in TABLE_4_3.items():
        q1e, q4e = math.sin(math.radians(th1) / 2), math.cos(math.radians(th1) / 2)
        a, b = e7_matrices(q1e, q4e, aero, **params)
        poles = np.array([np.linalg.eigvals(a - k * b @ kmat) for k in gains])
        nominal = np.linalg.eigvals(a - b @ kmat)
        # the attitude loop: without aerodynamics v and w are driven but do not feed back (poles at 0)
        rel = poles.real.max(axis=1) if aero else np.sort(poles.real, axis=1)[:, -3]
        stable = gains[rel < 0]
        out[case] = {"theta1e_deg": th1, "q1e": q1e, "q4e": q4e, "aero": aero, "gains": gains, "poles": poles,
                     "poles_k1": nominal,
                     "max_real_k1": float(nominal.real.max() if aero else np.sort(nominal.real)[-3]),
                     "stable_gain_range": [float(stable.min()), float(stable.max())] if len(stable) else None}
    return out


def table43_params_from(op) -> dict:
    """E.7's coefficients from an Appendix C operating point (analysis.linearize), with the vehicle
    taken as axisymmetric in its aerodynamics (M_beta = -M_alpha, C_Y_beta = -C_N_alpha)."""
    from aresi_cosim.components.common.quaternion import dcm_from_quat
    from aresi_cosim.components.vehicle import earth
    from . import linearize as lin
    t31 = lin.table31(op)
    x = op.x
    c = dcm_from_quat(x[6:10])
    g_b = c @ np.array(earth.gravity_eci(*x[0:3]))
    u0 = t31["V_ftps"]
    zw = t31["N_alpha_lbf_per_rad"] / (t31["m_slug"] * u0)
    return {"u0": u0, "g_x": float(g_b[0]), "z_w": zw, "y_v": -zw, "m_alpha": t31["M_alpha_per_s2"],
            "m_beta": -t31["M_alpha_per_s2"], "m_delta": t31["M_delta_per_s2"], "t_over_m": t31["Tc_lbf"] / t31["m_slug"]}


def critical_roll_error_deg(params: dict, aero: bool = True, kp: float = 1.3484, kd: float = 1.5023) -> float:
    """The smallest roll error theta1e (deg) at which E.7 (4.6 without the aerodynamics) is unstable at
    the nominal loop gain, by bisection; without the aerodynamics it is the 4.11 bound 2 acos(q4e)."""
    kmat = np.zeros((2, 6))
    kmat[0, 2], kmat[0, 4] = kd, 2 * kp
    kmat[1, 3], kmat[1, 5] = kd, 2 * kp

    def unstable(th1):
        a, b = e7_matrices(math.sin(math.radians(th1) / 2), math.cos(math.radians(th1) / 2), aero, **params)
        ev = np.linalg.eigvals(a - b @ kmat).real
        # without aerodynamics v and w are driven but do not feed back (poles at 0): the attitude loop
        return (ev.max() if aero else np.sort(ev)[-3]) >= 0
    return _first_true(unstable, 0.0, 179.0, 1e-4)


def _first_true(pred, lo: float, hi: float, tol: float) -> float:
    """The smallest x in [lo, hi] with pred(x), to tol, for a pred false below a point and true above
    it (bisection: stability flips at an eigenvalue crossing, not at a root of a smooth function);
    nan if pred does not flip over the interval."""
    if pred(lo) or not pred(hi):
        return float("nan")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if pred(mid) else (mid, hi)
    return hi


def smallest_stabilising_gamma(params: dict, case: int = 3, kp: float = 1.3484, kd: float = 1.5023) -> float:
    """The smallest gamma (4.30) at which the Table 4.3 case is stable at the nominal loop gain, by
    bisection on E.7 (the bound 4.34 comes from 4.6, without the aerodynamics)."""
    def stable(g):
        return table43_loci(params, gains=np.array([1.0]), kp=kp, kd=kd, gamma=g)[case]["max_real_k1"] < 0
    return _first_true(stable, 0.1, 20.0, 1e-6)


def analyze(out_dir) -> list:
    """`aresi analyze rolldrift`: rolldrift.json (B and the critical q4e at 60 s from Table 4.1, the roots
    of 4.7 over q4e, the gamma bound, Table 5.2) and Figure 4.5 (rolldrift_criterion.png)."""
    import json
    from pathlib import Path

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t = TABLE_4_1
    b = criterion_B(t["T"], t["l"], t["I"], t["Kp"], t["Kd"])
    k = t["T"] * t["l"] / t["I"]
    q4 = np.linspace(0.05, 1.0, 400)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(q4, (1 - q4**2) / q4, label="B = (1 - q4e^2) / q4e (4.13)")
    ax.axhline(b, color="tab:red", ls="--", lw=0.8, label=f"B = {b:.4f} at 60 s (Table 4.1)")
    ax.axvline(q4e_critical(b), color="tab:red", ls=":", lw=0.8, label=f"critical q4e = {q4e_critical(b):.4f}")
    ax.set_ylim(0, 5)
    ax.set_xlabel("q4e (-)")
    ax.set_ylabel("B = K Kd^2 / Kp (-)")
    ax.set_title("Roll-drift linear stability criterion (Figure 4.5): stable above the curve", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    png = out_dir / "rolldrift_criterion.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    summary = {"table_4_1": t, "B_t60": b, "q4e_critical_t60": q4e_critical(b),
               "roll_error_critical_deg": 2 * math.degrees(math.acos(q4e_critical(b))),
               "max_real_root_4_7": {f"{x:.2f}": float(max(char_poly_roots(x, k, t["Kp"], t["Kd"]).real))
                                     for x in (1.0, 0.9, 0.8, 0.7, 0.65, 0.6, 0.5, 0.3)},
               "gamma_bound_4_34": {f"{x:.2f}": gamma_bound(x, k, t["Kp"], t["Kd"]) for x in (0.9, 0.7, 0.5, 0.3, 0.17)},
               "table_5_2": oscillation_m2(TABLE_5_1["a"], TABLE_5_1["p"], TABLE_5_1["Kp_hat"], TABLE_5_1["Kd_hat"])}
    (out_dir / "rolldrift.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    return [out_dir / "rolldrift.json", png]
