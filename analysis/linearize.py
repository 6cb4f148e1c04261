"""Linearisation about the reference trajectory (Appendix C), analytic and numerical.

State x = (u, v, w, p, q, r, q1, q2, q3, q4): (u, v, w) the inertial velocity in body axes, the body
rates and the quaternion C^{B/I}; input u = (T_rcs, delta_y, delta_z); output
y = (2 q1e, 2 q2e, 2 q3e, p, q, r) with q_e the error from the operating point's attitude (C.16).

- `analytic(op)`: C.18-C.29 evaluated at the operating point. Printed typos are corrected where the
  derivation leaves no doubt, each named where it is used: C.23 (1,2) reads r0 Iyy + Izz r0 for
  r0 (Iyy - Izz), and its (2,1) entry carries Iyy where Izz - Ixx belongs; C.28 (1,3) adds c_y T;
  C.29 repeats the p row. The lever arms of C.11 and C.15 are [r x] with r the cg-to-point vector
  in body axes, computed as the vehicle component computes them (docs/conventions.md: the reference's
  stations are negative).
- `numerical(op)`: central differences of the vehicle component's own derivative function (the code
  the FMU runs), with the state mapped to and from (u, v, w) as above and the position held.
- The flexible extension C.31-C.35 adds the six modes of the flex component's data.

Appendix C leaves out what the numerical Jacobian keeps: the change of dynamic pressure and Mach with
the speed (drag and normal-force magnitude), the products of inertia, and the cg and mass changes
with time (a frozen-time linearisation). `compare` reports the difference both as matrices and as
the pitch-plane transfer function each one gives.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aresi_cosim.components.common.quaternion import dcm_from_quat
from aresi_cosim.components.vehicle import earth
from aresi_cosim.components.vehicle.dynamics import DY, DZ, Q1, RX, VX, WP, VehicleDynamics
from aresi_cosim.components.vehicle.mass_properties import lever_arm_body

STATE_NAMES = ("u", "v", "w", "p", "q", "r", "q1", "q2", "q3", "q4")
INPUT_NAMES = ("T_rcs", "delta_y", "delta_z")
OUTPUT_NAMES = ("2q1e", "2q2e", "2q3e", "p", "q", "r")


@dataclass
class OperatingPoint:
    t: float
    model: VehicleDynamics
    x: np.ndarray  # the vehicle component's full state at t
    u: tuple  # (delta_y, delta_z, T_rcs) in the component's order
    info: dict = field(default_factory=dict)
    scenario: str = ""  # the run it was taken from


def operating_point_from(res, t: float) -> OperatingPoint:
    """The vehicle's state at the last recorded point (time t) of a run, in a fresh vehicle
    component. res maps "vehicle.<name>" to the recorded arrays (a run's Results); the application
    runs the scenario (orchestrator.aresi.operating_point)."""
    k = -1
    model = VehicleDynamics()
    model.initialize(0.0)
    x = np.array(model.x, dtype=float)
    x[RX:RX + 3] = [res[f"vehicle.r_eci_{a}"][k] for a in "xyz"]
    x[VX:VX + 3] = [res[f"vehicle.v_eci_{a}"][k] for a in "xyz"]
    x[Q1:Q1 + 4] = [res[f"vehicle.q{i}"][k] for i in (1, 2, 3, 4)]
    x[WP:WP + 3] = [res[f"vehicle.{a}"][k] for a in "pqr"]
    x[DY], x[DZ] = res["vehicle.delta_y"][k], res["vehicle.delta_z"][k]
    u = (float(x[DY]), float(x[DZ]), 0.0)
    info: dict = {}
    model.derivatives(t, x, u, out=info)
    return OperatingPoint(t, model, x, u, info, getattr(res, "scenario", ""))


def _omega_e_cross(r) -> np.ndarray:
    we = earth.OMEGA_EARTH_RAD_S
    return np.array([-we * r[1], we * r[0], 0.0])


def _to_reduced(x: np.ndarray) -> np.ndarray:
    """(u, v, w) = the air-relative velocity in body axes (no wind), as the component forms it."""
    c = dcm_from_quat(x[Q1:Q1 + 4])
    return np.concatenate([c @ (x[VX:VX + 3] - _omega_e_cross(x[RX:RX + 3])), x[WP:WP + 3], x[Q1:Q1 + 4]])


def _tangent(qc) -> np.ndarray:
    """dq / d(theta) for q = q_c composed with a small body rotation theta: A32 of C.24 (4 x 3)."""
    q1, q2, q3, q4 = qc
    return 0.5 * np.array([[q4, -q3, q2], [q3, q4, -q1], [-q2, q1, q4], [-q1, -q2, -q3]])


def _reduced_derivative(op: OperatingPoint, xr: np.ndarray, ur: np.ndarray) -> np.ndarray:
    """d/dt (u, v, w, p, q, r, q1..q4) from the component's derivatives at the state xr = (u, v, w, p, q,
    r, theta1..3), the attitude being the operating point's rotated by the small body rotation theta
    (the quaternion stays a unit one, so C stays a rotation), the position held."""
    from aresi_cosim.components.common.quaternion import compose, small_rotation
    x = op.x.copy()
    q = np.array(compose(small_rotation(xr[6:9]), x[Q1:Q1 + 4]))  # C = C(theta) C(q_c): a body rotation
    c = dcm_from_quat(q)
    r = x[RX:RX + 3]
    x[VX:VX + 3] = c.T @ xr[0:3] + _omega_e_cross(r)
    x[WP:WP + 3] = xr[3:6]
    x[Q1:Q1 + 4] = q
    t_rcs, dy, dz = ur
    x[DY], x[DZ] = dy, dz  # ideal actuator: the gimbal angle is the state the forces use
    dx = op.model.derivatives(op.t, x, (dy, dz, t_rcs))
    # d/dt (C (v_I - w_E x r)) = C (a_I - w_E x v_I) - w x (u, v, w)
    duvw = c @ (dx[VX:VX + 3] - _omega_e_cross(x[VX:VX + 3])) - np.cross(xr[3:6], xr[0:3])
    return np.concatenate([duvw, dx[WP:WP + 3], dx[Q1:Q1 + 4]])


def _skew(v) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def numerical(op: OperatingPoint, rel_step: float = 1e-6):
    """(A, B) by central differences of the component's derivatives about the operating point, in the
    coordinates (u, v, w, p, q, r, theta1..3): A is 10 x 9 (the rows are d/dt of the 10 states of
    Appendix C); compare its attitude columns with A_analytic[:, 6:] @ _tangent(q_c)."""
    x0 = _to_reduced(op.x)
    xr0 = np.concatenate([x0[0:6], np.zeros(3)])
    u0 = np.array([op.u[2], op.u[0], op.u[1]])
    scale_x = np.array([max(1.0, abs(x0[0]))] * 3 + [1e-2] * 3 + [1e-2] * 3)
    scale_u = np.array([1e4, 1e-2, 1e-2])
    a = np.zeros((10, 9))
    b = np.zeros((10, 3))
    for j in range(9):
        dxj = rel_step * scale_x[j]
        e = np.zeros(9)
        e[j] = dxj
        a[:, j] = (_reduced_derivative(op, xr0 + e, u0) - _reduced_derivative(op, xr0 - e, u0)) / (2 * dxj)
    for j in range(3):
        duj = rel_step * scale_u[j]
        e = np.zeros(3)
        e[j] = duj
        b[:, j] = (_reduced_derivative(op, xr0, u0 + e) - _reduced_derivative(op, xr0, u0 - e)) / (2 * duj)
    return a, b


def _c_g_partials(qc, g) -> np.ndarray:
    """d(C(q) g)/dq, 3 x 4: the coefficients of dq in C.4-C.6 (A13 of C.21)."""
    q1, q2, q3, q4 = qc
    gx, gy, gz = g
    return np.array([
        [2 * gy * q2 + 2 * gz * q3, -4 * gx * q2 + 2 * gy * q1 - 2 * gz * q4,
         -4 * gx * q3 + 2 * gy * q4 + 2 * gz * q1, 2 * gy * q3 - 2 * gz * q2],
        [2 * gx * q2 - 4 * gy * q1 + 2 * gz * q4, 2 * gx * q1 + 2 * gz * q3,
         -2 * gx * q4 - 4 * gy * q3 + 2 * gz * q2, -2 * gx * q3 + 2 * gz * q1],
        [2 * gx * q3 - 2 * gy * q4 - 4 * gz * q1, 2 * gx * q4 + 2 * gy * q3 - 4 * gz * q2,
         2 * gx * q1 + 2 * gy * q2, 2 * gx * q2 - 2 * gy * q1],
    ])


def analytic(op: OperatingPoint):
    """(A, B, C) of C.17-C.29 at the operating point (typos corrected as the module docstring says)."""
    m_ = op.model
    x = op.x
    info = op.info
    qc = x[Q1:Q1 + 4]
    u0, v0, w0 = _to_reduced(x)[0:3]  # air-relative, body axes: Appendix C's V_m and V_m,xb are its size and u0
    p0, q0, r0 = x[WP:WP + 3]
    mass, thrust = info["mass"], info["thrust"]
    inertia = np.array(info["inertia"]).reshape(3, 3)
    ixx, iyy, izz = inertia[0, 0], inertia[1, 1], inertia[2, 2]
    coef = info["coef"]
    qs = info["qbar"] * m_.s_ref
    rx, ry, rz = x[RX:RX + 3]
    vm = float(np.sqrt(u0 * u0 + v0 * v0 + w0 * w0))
    vm_xb = float(u0)
    g = np.array(earth.gravity_eci(rx, ry, rz))
    cg = info["cg"]
    r_a = np.array(lever_arm_body((m_.x_a, 0.0, 0.0), cg))
    r_g = np.array(lever_arm_body((m_.x_g, 0.0, 0.0), cg))

    # C.10: aerodynamic force per (du, dv, dw)
    df = np.zeros((3, 3))
    df[1, 1] = coef.C_Y_beta * qs / vm
    df[2, 2] = -coef.C_N_alpha * qs / vm_xb
    # C.11: moment = [r_a x] dF + the moment-coefficient terms
    dm = _skew(r_a) @ df
    dm[1, 2] += coef.C_Mp_alpha * qs * m_.b_ref / vm_xb
    dm[2, 1] += coef.C_My_beta * qs * m_.b_ref / vm
    dm[0, 1] += coef.C_Mr_beta * qs * m_.b_ref / vm  # roll moment due to sideslip (0 in the reference data)
    i_inv = np.diag([1 / ixx, 1 / iyy, 1 / izz])

    a = np.zeros((10, 10))
    a[0:3, 0:3] = -_skew((p0, q0, r0)) + df / mass                        # A11 (C.19)
    a[0:3, 3:6] = _skew((u0, v0, w0))                                     # A12 (C.20): -w x (u,v,w) = (u,v,w) x w
    a[0:3, 6:10] = _c_g_partials(qc, g)                                   # A13 (C.21)
    a[3:6, 0:3] = i_inv @ dm                                              # A21 (C.22)
    a[3:6, 3:6] = i_inv @ np.array([[0.0, (iyy - izz) * r0, (iyy - izz) * q0],   # A22 (C.23, corrected)
                                    [(izz - ixx) * r0, 0.0, (izz - ixx) * p0],
                                    [(ixx - iyy) * q0, (ixx - iyy) * p0, 0.0]])
    q1, q2, q3, q4 = qc
    a[6:10, 3:6] = 0.5 * np.array([[q4, -q3, q2], [q3, q4, -q1], [-q2, q1, q4], [-q1, -q2, -q3]])   # A32 (C.24)
    a[6:10, 6:10] = 0.5 * np.array([[0, r0, -q0, p0], [-r0, 0, p0, q0], [q0, -p0, 0, r0],          # A33 (C.25)
                                    [-p0, -q0, -r0, 0]])
    b = np.zeros((10, 3))
    b[1, 2] = -thrust / mass                                              # B1 (C.27)
    b[2, 1] = thrust / mass
    dfr = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -thrust], [0.0, thrust, 0.0]])  # C.14
    b[3:6, :] = i_inv @ (np.diag([1.0, 0.0, 0.0]) + _skew(r_g) @ dfr)     # B2 (C.28 with C.15)
    cmat = np.zeros((6, 10))
    cmat[0:3, 6:10] = 2 * np.array([[q4, q3, -q2, -q1], [-q3, q4, q1, -q2], [q2, -q1, q4, -q3]])  # C.16
    cmat[3:6, 3:6] = np.eye(3)                                            # C.29, rows p, q, r
    return a, b, cmat


def flexible(a, b, cmat, op: OperatingPoint):
    """Â, B̂, Ĉ of C.31-C.35: the rigid model with the six modes of 2.56 driven by the thrust
    force Phi' F_rkt (F_rkt = m B1 u) and sensed as 2 q_e + Psi eta and omega + Psi eta_dot."""
    from aresi_cosim.components.flex.modes import load_modes
    d = load_modes()
    n = len(d.frequency)
    w = np.asarray(d.frequency, dtype=float)
    ah = np.zeros((10 + 2 * n, 10 + 2 * n))
    ah[:10, :10] = a
    ah[10:10 + n, 10 + n:] = np.eye(n)
    ah[10 + n:, 10:10 + n] = -np.diag(w**2)
    ah[10 + n:, 10 + n:] = -2 * d.zeta * np.diag(w)
    bh = np.zeros((10 + 2 * n, 3))
    bh[:10] = b
    bh[10 + n:] = np.asarray(d.phi).T @ (op.info["mass"] * b[0:3])
    ch = np.zeros((6, 10 + 2 * n))
    ch[:, :10] = cmat
    ch[0:3, 10:10 + n] = d.psi
    ch[3:6, 10 + n:] = d.psi
    return ah, bh, ch


def pitch_tf(a, b, cmat):
    """theta(s)/delta_y(s) as 2 q2e / delta_y (python-control), all other inputs and outputs dropped."""
    import control as ct
    return ct.ss2tf(ct.ss(a, b[:, [1]], cmat[[1], :], 0.0))


def table31(op: OperatingPoint) -> dict:
    """The Table 3.1 parameters from the reduced pitch-plane model C.30 of the analytic linearisation:
    M_alpha = A21(q, w) V_m,xb, M_delta = B2(q, delta_y), N_alpha = C_N_alpha Q S, with m, T, V and I_y
    of the operating point."""
    a, b, _ = analytic(op)
    vm_b = _to_reduced(op.x)[0:3]
    info = op.info
    inertia = np.array(info["inertia"]).reshape(3, 3)
    return {"Iy_slugft2": float(inertia[1, 1]), "m_slug": float(info["mass"]), "Tc_lbf": float(info["thrust"]),
            "V_ftps": float(info["vm"]), "C_N_alpha_per_rad": float(info["coef"].C_N_alpha),
            "N_alpha_lbf_per_rad": float(info["coef"].C_N_alpha * info["qbar"] * op.model.s_ref),
            "M_alpha_per_s2": float(a[4, 2] * vm_b[0]), "M_delta_per_s2": float(b[4, 1]),
            "x_cg_ft": float(op.model.x_g - info["cg"][0]),
            "x_cp_ft": float(a[4, 2] * vm_b[0] * inertia[1, 1] / (info["coef"].C_N_alpha * info["qbar"]
                                                                    * op.model.s_ref))}


def net_acceleration(op: OperatingPoint) -> dict:
    """Table 3.1's "(F - D)/m" read two ways at the operating point (ft/s^2): the body-x component of
    gravity with its sign turned, -g_x (the coefficient that stands in eq C.30a's place), and the
    thrust's body-x component less the axial aerodynamic force (C_A Q S less the base force), over
    the mass."""
    x, info = op.x, op.info
    g_body = dcm_from_quat(x[Q1:Q1 + 4]) @ np.array(earth.gravity_eci(*x[RX:RX + 3]))
    drag = info["coef"].C_A * info["qbar"] * op.model.s_ref - op.model.aero.base_force(info["h"])
    return {"minus_g_x_body": float(-g_body[0]), "thrust_minus_drag_over_m": float((info["f_rkt"][0] - drag)
                                                                                   / info["mass"]),
            "g_body": [float(c) for c in g_body]}


def compare(op: OperatingPoint) -> dict:
    """Analytic against numerical, in the numerical coordinates (the analytic attitude columns mapped
    by dq/dtheta): the largest entry difference scaled by the numerical column's largest entry, the
    relative Frobenius norm, and both pitch transfer functions."""
    an, bn, cm = analytic(op)
    nu, bu = numerical(op)
    t = _tangent(op.x[Q1:Q1 + 4])
    an9 = np.hstack([an[:, 0:6], an[:, 6:10] @ t])
    col = np.maximum(np.abs(nu).max(axis=0), 1e-12)
    diff = np.abs(an9 - nu) / col
    i, j = np.unravel_index(np.argmax(diff), diff.shape)
    colb = np.maximum(np.abs(bu).max(axis=0), 1e-12)
    diffb = np.abs(bn - bu) / colb
    return {"A_analytic": an, "A_analytic_mapped": an9, "A_numerical": nu, "B_analytic": bn, "B_numerical": bu,
            "C": cm, "A_max_scaled_difference": float(diff.max()),
            "A_worst_entry": (STATE_NAMES[i], (STATE_NAMES[:6] + ("theta1", "theta2", "theta3"))[j]),
            "B_max_scaled_difference": float(diffb.max()),
            "A_relative_frobenius": float(np.linalg.norm(an9 - nu) / np.linalg.norm(nu)),
            "B_relative_frobenius": float(np.linalg.norm(bn - bu) / np.linalg.norm(bu))}


def numerical_full(op: OperatingPoint, nu=None, bu=None):
    """The numerical model in Appendix C's 10 coordinates, for transfer functions: the attitude
    columns spread over the quaternion with the pseudo-inverse of dq/dtheta (the quaternion norm
    direction gets no dynamics, as in C.25 at zero rates). nu, bu: numerical(op) if already made
    (compare returns them as A_numerical, B_numerical)."""
    if nu is None:
        nu, bu = numerical(op)
    t = _tangent(op.x[Q1:Q1 + 4])
    return np.hstack([nu[:, 0:6], nu[:, 6:9] @ np.linalg.pinv(t)]), bu


def analyze(out_dir, op: OperatingPoint) -> list:
    """`aresi analyze linearize`: linearize.json (both models, their agreement, Table 3.1 through C.30,
    the pitch transfer functions) and linearize.png (their Bode plots against 3.35)."""
    import json
    from pathlib import Path

    import control as ct
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .pitch_plane import rigid_pitch_tf

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cmp = compare(op)
    an_full, _ = numerical_full(op, cmp["A_numerical"], cmp["B_numerical"])
    tfs = {"analytic": pitch_tf(cmp["A_analytic"], cmp["B_analytic"], cmp["C"]),
           "numerical": pitch_tf(an_full, cmp["B_numerical"], cmp["C"]), "eq_3_35": rigid_pitch_tf()}

    def roots(g, kind):
        r = ct.poles(g) if kind == "poles" else ct.zeros(g)
        return [[float(v.real), float(v.imag)] for v in np.sort_complex(r)]
    summary = {
        "time_s": op.t, "scenario": op.scenario, "states": STATE_NAMES, "inputs": INPUT_NAMES, "outputs": OUTPUT_NAMES,
        "A_analytic": cmp["A_analytic"].tolist(), "B_analytic": cmp["B_analytic"].tolist(), "C": cmp["C"].tolist(),
        "A_numerical_theta_coordinates": cmp["A_numerical"].tolist(), "B_numerical": cmp["B_numerical"].tolist(),
        "agreement": {k: cmp[k] for k in ("A_relative_frobenius", "B_relative_frobenius", "A_max_scaled_difference",
                                          "A_worst_entry", "B_max_scaled_difference")},
        "table31_through_c30": table31(op),
        "pitch_tf": {k: {"poles": roots(g, "poles"), "zeros": roots(g, "zeros")} for k, g in tfs.items()},
    }
    ah, bh, ch = flexible(cmp["A_analytic"], cmp["B_analytic"], cmp["C"], op)
    gf = pitch_tf(ah, bh, ch)
    summary["pitch_tf_flexible_c31_c35"] = {"poles": roots(gf, "poles"), "zeros": roots(gf, "zeros"),
                                            "note": "measured 2 q2e / delta_y with the six modes (3.41 keeps the "
                                                    "three pitch modes on the Table 3.1 plant)"}
    (out_dir / "linearize.json").write_text(json.dumps(summary, indent=2) + "\n")
    w = np.geomspace(1e-3, 10.0, 500)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for (k, g), style in zip(tfs.items(), ("-", "--", ":")):
        resp = np.array([complex(g(1j * x)) for x in w])
        a1.semilogx(w, 20 * np.log10(np.abs(resp)), style, label=k.replace("_", " "))
        a2.semilogx(w, np.degrees(np.unwrap(np.angle(resp))), style)
    a1.set_ylabel("|theta / delta_y| (dB)")
    a2.set_ylabel("phase (deg)")
    a2.set_xlabel("frequency (rad/s)")
    a1.set_title(f"Rigid pitch transfer function at t = {op.t:g} s: Appendix C (analytic, numerical) and 3.35", fontsize=10)
    a1.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    png = out_dir / "linearize.png"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return [out_dir / "linearize.json", png]
