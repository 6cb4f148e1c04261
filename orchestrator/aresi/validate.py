"""`aresi validate`: every check against the dissertation, as validation.json and validation.md.

Each check is an object with id, description, source (equation/table/figure), reference, value,
tolerance, unit, status and note. status: "pass" / "fail" against the tolerance; "reported" where the
reference states no number to meet or is itself inconsistent (both values are given, with which one is
self-consistent); "not_implemented" for an analysis this version does not have yet.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from analysis import pitch_plane as pp
from analysis import rolldrift as rd

from .linear import operating_point


def _check(id, description, source, reference, value, unit, tol=None, rel=True, status=None, note=""):
    if status is None:
        ref = np.atleast_1d(np.asarray(reference, dtype=float))
        val = np.atleast_1d(np.asarray(value, dtype=float))
        err = np.abs(val - ref) / (np.abs(ref) if rel else 1.0)
        status = "pass" if val.shape == ref.shape and np.all(err <= tol) else "fail"
    return {"id": id, "description": description, "source": source, "reference": reference, "value": value,
            "tolerance": None if tol is None else (f"relative {tol:g}" if rel else f"absolute {tol:g}"),
            "unit": unit, "status": status, "note": note}


def _our_b() -> float:
    """B of 4.10 with K = M_delta of the Appendix C linearisation of our rigid ascent at 60 s."""
    from analysis import linearize as lin
    t31 = lin.table31(operating_point(60.0, "rigid"))
    return rd.criterion_B(t31["M_delta_per_s2"], 1.0, 1.0, rd.TABLE_4_1["Kp"], rd.TABLE_4_1["Kd"])


def _distance_flown(res) -> float:
    """Straight-line distance from the pad at the end of a run (ft)."""
    return float(np.sqrt(sum(res[f"vehicle.pos_pad_{a}"][-1] ** 2 for a in ("up", "east", "north"))))


def _matched(found, expected):
    """The found roots nearest each expected one, in the expected order."""
    found = list(found)
    out = []
    for e in expected:
        k = int(np.argmin([abs(f - e) for f in found]))
        out.append(found.pop(k))
    return out


def _zpk(tf):
    num = np.trim_zeros(np.asarray(tf.num[0][0], dtype=float), "f")
    den = np.asarray(tf.den[0][0], dtype=float)
    return np.roots(num), np.roots(den), num[0] / den[0]


def _cplx(xs):
    return [float(x.real) if abs(x.imag) < 1e-12 else [float(x.real), float(x.imag)] for x in xs]


def _rigid_tf_checks() -> list:
    """The rigid pitch transfer function 3.35 from Table 3.1."""
    out = []
    z, p, k = _zpk(pp.rigid_pitch_tf())
    ref_p, ref_z = [-0.6330, 0.6005, 0.01942], [-0.04309]
    out.append(_check("rigid_tf_t60_poles", "Rigid pitch transfer function poles from Table 3.1", "eq 3.35",
                      ref_p, [float(v.real) for v in _matched(p, ref_p)], "1/s", 2e-3))
    out.append(_check("rigid_tf_t60_zeros", "Rigid pitch transfer function zero", "eq 3.35", ref_z,
                      [float(v.real) for v in _matched(z, ref_z)], "1/s", 2e-3))
    out.append(_check("rigid_tf_t60_gain", "Rigid pitch transfer function gain", "eq 3.35", 0.5726, float(k),
                      "1/s^2", 1e-3))
    return out


def _flex_tf_and_loop_checks() -> list:
    """The flexible transfer function 3.41, the PD loop with and without the NMP filters, margins."""
    out = []
    g = pp.rigid_pitch_tf() + pp.flex_tf(pp.TABLE_3_1.Tc, "pitch")
    z, p, k = _zpk(g)
    ref_z = [-0.041, -3.68, 3.75, *np.roots([1, -35, 510]), *np.roots([1, 35, 512])]
    ref_p = [-0.63, 0.019, 0.60, *np.roots([1, 0.06, 36.56]), *np.roots([1, 0.14, 202.2]), *np.roots([1, 0.27, 738])]
    mz, mp = _matched(z, ref_z), _matched(p, ref_p)
    out.append(_check("flex_tf_t60_poles", "Flexible pitch transfer function poles (rigid + 3 bending modes)",
                      "eq 3.41", _cplx(ref_p), _cplx(mp), "1/s",
                      status="pass" if all(abs(a - b) <= max(0.02 * abs(b), 5e-4) for a, b in zip(mp, ref_p))
                      else "fail", note="each root within 2 % (or 0.0005 for the 0.019 printed with 2 digits)"))
    out.append(_check("flex_tf_t60_zeros", "Flexible pitch transfer function zeros", "eq 3.41", _cplx(ref_z),
                      _cplx(mz), "1/s", status="pass" if all(abs(a - b) <= 0.02 * abs(b) for a, b in zip(mz, ref_z))
                      else "fail", note="each root within 2 %"))
    out.append(_check("flex_tf_t60_gain", "Flexible pitch transfer function gain", "eq 3.41", -0.9036, float(k),
                      "1/s^2", 0.02))
    nof = pp.closed_loop_poles(pp.loop_tf(g, filters=False))
    withf = pp.closed_loop_poles(pp.loop_tf(g, filters=True))
    bad = sorted(round(float(v.imag), 2) for v in nof if v.real > 0 and v.imag > 1)
    out.append(_check("pd_no_filters_max_real_pole", "PD loop without the NMP filters: largest closed-loop real "
                      "part (bending modes 1 and 3 unstable)", "Figure 3.9, section 3.4", "> 0",
                      float(max(nof.real)), "1/s", status="pass" if max(nof.real) > 0 and len(bad) == 2 else "fail",
                      note=f"unstable poles at {bad} rad/s (modes 1 and 3 near 6 and 27 rad/s)"))
    out.append(_check("pd_nmp_max_real_pole", "PD loop with the NMP filters 3.42-3.43: largest closed-loop real part",
                      "Figure 3.10, eqs 3.42-3.43", "< 0", float(max(withf.real)), "1/s",
                      status="pass" if max(withf.real) < 0 else "fail"))
    m = pp.all_margins(pp.loop_tf(g, filters=True))
    low = int(np.argmin(m["phase_crossover_rad_s"]))
    pm0 = int(np.argmin(m["gain_crossover_rad_s"]))
    out.append(_check("margins_pd_nmp_t60", "Rigid-body gain and phase margins of the filtered PD loop", "section 3.5",
                      {"gain_margin_db": 6.0, "phase_margin_deg": 30.0},
                      {"gain_margin_db": m["gain_margins_db"][low], "at_rad_s": m["phase_crossover_rad_s"][low],
                       "phase_margin_deg": m["phase_margins_deg"][pm0], "all": m}, "dB, deg", status="reported",
                      note="the stated +-6 dB / 30 deg requirement is not met by the Table 4.1 gains with these "
                           "filters on the Table 3.1 plant (DESIGN.md); the computed margins are reported"))
    # the loop every flight runs: the same PD law and filters plus the pitch integral (Kiy)
    ki = pp.flown_pitch_integral_gain()
    flown = pp.loop_tf(g, filters=True, ki=ki)
    mf = pp.all_margins(flown)
    lowf = int(np.argmin(mf["phase_crossover_rad_s"]))
    pmf = int(np.argmin(mf["gain_crossover_rad_s"]))
    polesf = pp.closed_loop_poles(flown)
    slow = lambda poles: float(max(v.real for v in poles if v.real < 0 and abs(v.imag) < 1.0))  # noqa: E731
    out.append(_check("margins_flown_loop_t60", f"Gain and phase margins of the loop as flown (PD, filters and the "
                      f"pitch integral Kiy = {ki:g} /s) beside the dissertation's PD loop", "section 3.5, eq 2.47b",
                      {"gain_margin_db": m["gain_margins_db"][low], "phase_margin_deg": m["phase_margins_deg"][pm0],
                       "slowest_real_part_1_s": slow(withf)},
                      {"gain_margin_db": mf["gain_margins_db"][lowf], "at_rad_s": mf["phase_crossover_rad_s"][lowf],
                       "phase_margin_deg": mf["phase_margins_deg"][pmf], "slowest_real_part_1_s": slow(polesf),
                       "max_real_part_1_s": float(max(polesf.real)), "all": mf}, "dB, deg, 1/s",
                      status="pass" if max(polesf.real) < 0 else "fail",
                      note="the reference column is the PD loop the dissertation analyses; the flown loop must be "
                           "stable (pass) and its margins are reported: the integral lowers the low-frequency gain "
                           "margin and the phase margin and slows the slowest real pole"))
    return out


def _robust_and_wind_checks(progress, out_dir: Path | None) -> list:
    """The bending weights 3.51, mu, and Hoelkner's drift-minimum steady drift."""
    out = []
    from analysis import hoelkner as hk
    from analysis import robust as rb
    wts = [c for *_, c in rb.bending_weights()]
    ref_w = [(-0.002111, -2.681), (0.003789, 11.31), (-0.01149, -65.53)]
    out.append(_check("bending_weights_3_51", "Bending-frequency weights W_i = w1 s + w0 of the three pitch modes",
                      "eqs 3.49, 3.51a-c", ref_w, [list(c) for c in wts], "s, 1", 2e-3,
                      note="3.49 needs the squared nominal frequency in its constant term (DESIGN.md); with it "
                           "3.51a-c are reproduced"))
    progress("mu bounds (about 45 s) ...")
    mu = rb.mu_analysis()
    if out_dir is not None:
        rb.plot_mu(mu, Path(out_dir) / "mu.png")
    out.append(_check("mu_peak", "Peak of mixed mu (rigid multiplicative W_I of 3.45, complex; bending frequencies "
                      "+-10 %, real)", "Figure 3.21, eqs 3.44-3.53", rb.MU_REFERENCE, mu["peak_upper"], "-",
                      status="reported",
                      note=f"upper bound (slycot AB13MD) {mu['peak_upper']:.4f} at {mu['w_peak_upper']:.3f} rad/s; the "
                           f"lower bound (a destabilising Delta) reaches {mu['peak_lower']:.4f} there, so mu itself is "
                           "above 1: the loop is not robustly stable for this uncertainty set by about 2.5 %, where "
                           "the reference reports 0.8858. The interconnection is written out in analysis/robust.py "
                           "and checked by the determinant identity (tests/analysis/test_robust.py); the peak is "
                           "from the bending part (a W_I fitted here from 50 Table 3.4 samples moves it to 1.028). "
                           "With 10 % less loop gain the peak is 0.933. The reference's controller for this "
                           "analysis may differ from Table 4.1 (DESIGN.md). `aresi analyze mu` draws Figure 3.21. "
                           "mu above 1 comes from 3.48 as written: its W_i (3.49) move a frequency by "
                           "sqrt(1 - 0.21) at Delta = -1, 11.1 % rather than 10 %, and at the vertex (-1, +1, -1) that "
                           "alone destabilises the loop near 21.9 rad/s; with exact +-10 % shifts the loop is stable "
                           "everywhere (mu_exact_frequency_shifts). The reference's statement (mu < 1, robustly "
                           "stable) holds for the +-10 % frequencies it means, not for 3.48 as written."))
    ki = pp.flown_pitch_integral_gain()
    progress("mu of the loop as flown (about 45 s) ...")
    muf = rb.mu_analysis(ki=ki)
    out.append(_check("mu_peak_flown_loop", f"Peak of mixed mu of the loop as flown (the PD law, the NMP filters and "
                      f"the pitch integral Kiy = {ki:g} /s), the uncertainty of mu_peak", "eqs 3.44-3.53, 2.47b",
                      mu["peak_upper"], muf["peak_upper"], "-", status="reported",
                      note=f"reference column: the PD loop's upper bound; the flown loop's upper bound "
                           f"{muf['peak_upper']:.4f} at {muf['w_peak_upper']:.3f} rad/s, lower bound "
                           f"{muf['peak_lower']:.4f} at {muf['w_peak_lower']:.3f} rad/s: the same bending peak, the "
                           "integral acts far below it"))
    shifts = {"pd": rb.exact_frequency_shifts(), "flown": rb.exact_frequency_shifts(ki=ki)}
    stable = all(v["exact_worst_real_part_1_s"] < 0 and v["exact_with_rigid_samples_worst_real_part_1_s"] < 0
                 for v in shifts.values())
    out.append(_check("mu_exact_frequency_shifts", "Worst closed-loop real part with the bending frequencies moved "
                      "exactly +-10 % (an 11^3 grid with its vertices; and the vertices on 50 Table 3.4 dispersions "
                      "of the rigid plant), beside the shifts of 3.48 as written", "eqs 3.46-3.50, section 3.6.2",
                      {"as_written_worst_real_part_1_s": shifts["pd"]["as_written_worst_real_part_1_s"],
                       "at": shifts["pd"]["as_written_worst_at"], "rad_s": shifts["pd"]["as_written_worst_rad_s"]},
                      shifts, "1/s", status="pass" if stable else "fail",
                      note="pass: every exact +-10 % point is stable, for the PD loop and the loop as flown, with "
                           "and without the rigid dispersions; the reference column is 3.48 as written, whose "
                           "11.1 % drop at Delta = -1 makes the vertex (-1, +1, -1) unstable"))
    k3 = hk.drift_minimum_k3(pp.TABLE_4_1_GAINS[0])
    ratio = hk.steady_drift_ratio((*pp.TABLE_4_1_GAINS, k3))
    out.append(_check("drift_minimum_steady_drift_ratio", "Steady drift ratio Z_dot/V_w for a step wind with the "
                      "drift-minimum gains (Table 4.1 K1, K2; K3 from 3.28)", "eqs 3.24-3.28", "|ratio| < 1", ratio,
                      "-", status="pass" if -1.0 < ratio < 0.0 else "fail",
                      note=f"K3 = {k3:.4f}; with any other stable gains the ratio is -1 (3.24, tested). 3.26 as "
                           "printed gives -1/(1+C) = "
                           f"{-1 / (1 + hk.c_326((*pp.TABLE_4_1_GAINS, k3))):.5f}; its denominator should be "
                           "K2 (Tc M_alpha + M_delta N_alpha), which gives the simulated value"))
    return out


def _roll_drift_checks() -> list:
    """The roll-drift criterion 4.10-4.11, the Table 4.3 loci and the 4.34 gamma bound."""
    out = []
    t41 = rd.TABLE_4_1
    b = rd.criterion_B(t41["T"], t41["l"], t41["I"], t41["Kp"], t41["Kd"])
    our_b = _our_b()
    out.append(_check("rolldrift_B_t60", "Roll-drift stability parameter B = K Kd^2/Kp, K = T l / I, Table 4.1",
                      "eq 4.10, Table 4.1", 0.9595, b, "-", 2e-3,
                      note=f"from Table 4.1 as printed (l = 53 ft); with l = x_cg = 53.19 ft of Table 3.1 it is "
                           f"{rd.criterion_B(t41['T'], 53.19, t41['I'], t41['Kp'], t41['Kd']):.4f}; from our own model "
                           "at 60 s (K = M_delta of the Appendix C linearisation of the rigid ascent) it is "
                           f"{our_b:.4f}, {100 * (our_b / 0.9595 - 1):+.2f} % from the reference"))
    out.append(_check("rolldrift_q4e_critical_t60", "Critical q4e of the 4.11 criterion at the reference B",
                      "eq 4.11", 0.6294, rd.q4e_critical(0.9595), "-", 2e-4,
                      note=f"with our B = {b:.4f}: {rd.q4e_critical(b):.4f}, a roll error of "
                           f"{2 * math.degrees(math.acos(rd.q4e_critical(b))):.1f} deg (reference: about 102 deg)"))
    par = rd.table43_params_from(operating_point(60.0, "rigid"))
    loci = rd.table43_loci(par, gains=np.array([1.0]))
    g4 = rd.table43_loci(par, gains=np.array([1.0]), gamma=4.0)[3]["max_real_k1"]
    ok = loci[1]["max_real_k1"] < 0 and loci[2]["max_real_k1"] < 0 and loci[3]["max_real_k1"] > 0 and g4 < 0
    out.append(_check("table43_root_loci", "Table 4.3 cases at the nominal loop gain: largest closed-loop real part "
                      "(E.7; 4.6 without aerodynamics)", "Table 4.3, Figures 4.6-4.8, 4.33, Appendix E",
                      {"case1": "< 0", "case2": "< 0", "case3": "> 0 (unstable)", "case3_gamma4": "< 0"},
                      {"case1": loci[1]["max_real_k1"], "case2": loci[2]["max_real_k1"], "case3": loci[3]["max_real_k1"],
                       "case3_gamma4": g4}, "1/s", status="pass" if ok else "fail",
                      note="coefficients from our rigid trajectory at 60 s (analysis.linearize), the vehicle "
                           "taken as aerodynamically axisymmetric; E.7 prints +2 g_x in the w row where E.2 has "
                           "-g_x theta, and E.7's sign is the physical one"))
    q4e2 = loci[2]["q4e"]
    bound = rd.gamma_bound(q4e2, par["m_delta"], t41["Kp"], t41["Kd"])
    g2 = rd.smallest_stabilising_gamma(par, 2)
    g3 = rd.smallest_stabilising_gamma(par, 3)
    out.append(_check("rolldrift_gamma_bound", "The 4.34 bound on gamma at Table 4.3 case 2 (q4e = 0.766) against the "
                      "smallest gamma that stabilises E.7", "eqs 4.30-4.34, Figure 4.33", bound,
                      {"case2_no_aero": g2, "case3_aero": g3}, "-",
                      status="pass" if abs(g2 - bound) <= 1e-4 * bound and g3 < 4.0 else "fail",
                      note=f"4.34 from 4.6 gives {bound:.4f}; bisection on the eigenvalues of 4.6 gives {g2:.4f}. "
                           f"With the aerodynamics of case 3 the bound is higher, {g3:.4f}, and gamma = 4 "
                           "(Figure 4.33) is above it. Along the nonlinear roll-drift run the bound is checked in "
                           "tests/system/test_roll_drift.py (gamma 1.5 fails, 4 holds)"))
    return out


def _oscillation_checks() -> list:
    """The steady oscillation M2 of Table 5.2."""
    out = []
    t51 = rd.TABLE_5_1
    m2 = rd.oscillation_m2(t51["a"], t51["p"], t51["Kp_hat"], t51["Kd_hat"])
    ref = {"c1": 0.7768, "omega": 0.6994, "tau": -1.3963, "R": 0.05979, "R_hat": 0.08348}
    ok = all(abs(m2[k] - v) <= 5e-4 * abs(v) + 5e-5 for k, v in ref.items())
    out.append(_check("oscillation_m2", "Steady oscillation M2 from the quartic 5.14 and the constants 5.13",
                      "Table 5.2, eqs 5.13-5.14", {**ref, "c4": 0.6242, "theta_deg": -36.90},
                      {k: m2[k] for k in ("c1", "omega", "tau", "R", "R_hat", "c4", "theta_deg")}, "rad, rad/s, deg",
                      status="pass" if ok else "fail",
                      note="c1, omega, tau, R, R_hat checked to the printed digits. The reference's c4 = 0.6242 and "
                           f"theta = -36.90 deg are not consistent with 5.13: c4 = {m2['c4']:.4f} (|c4| = "
                           f"sqrt(1 - c1^2 - R^2) = {math.sqrt(1 - m2['c1']**2 - m2['R']**2):.4f}, the q4 of Table "
                           f"5.3) and theta = {m2['theta_deg']:.2f} deg are the self-consistent values"))
    return out


def linear_checks(progress=print, out_dir: Path | None = None) -> list:
    return [*_rigid_tf_checks(), *_flex_tf_and_loop_checks(), *_robust_and_wind_checks(progress, out_dir),
            *_roll_drift_checks(), *_oscillation_checks()]


def _plot_onset(path: Path, t, q4e, crit, t_lin, t_nl) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots import save_figure
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, q4e, label="|q4e| along the roll-drift run")
    ax.plot(t, crit, "--", label="4.11 bound, B(t) = K(t) Kd^2/Kp")
    for x, lab, c in ((t_lin, "4.11 crossed", "tab:orange"), (t_nl, "nonlinear divergence", "tab:red")):
        if x is not None:
            ax.axvline(x, color=c, lw=0.8, label=f"{lab}: {x:.1f} s")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("q4e (-)")
    ax.set_title("Roll drift: linear criterion 4.11 against the nonlinear run (Figures 4.1-4.5)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return save_figure(fig, path)


def _plot_fig432(path: Path, runs: dict, azimuth: float) -> Path:
    """Figure 4.32: altitude against downrange for each run, and each run's distance from the first."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .outcomes import trajectory_distance
    from .plots import save_figure
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    ref = None
    for label, r in runs.items():
        down = r["vehicle.pos_pad_north"] * np.cos(azimuth) + r["vehicle.pos_pad_east"] * np.sin(azimuth)
        line, = a.plot(down / 1000.0, r["vehicle.pos_pad_up"] / 1000.0, label=label)
        if ref is None:
            ref = r
            continue
        b.plot(r.time, trajectory_distance(r, ref), label=label, color=line.get_color())
    a.set_xlabel("downrange along the launch azimuth (kft)")
    a.set_ylabel("height above the pad (kft)")
    a.set_title("Ascent trajectories (Figure 4.32)")
    b.set_xlabel("time (s)")
    b.set_ylabel(f"distance from '{next(iter(runs))}' (ft)")
    b.set_title("Distance between the trajectories")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    return save_figure(fig, path)


def nonlinear_checks(progress=print, out_dir: Path | None = None) -> list:
    from .outcomes import nominal_outcomes, trajectory_distance
    from .runner import run
    out = []
    progress("nominal ascent (in-process) ...")
    nom = run("nominal")
    o = nominal_outcomes(nom)
    q0 = [float(nom[f"vehicle.q{k}"][0]) for k in (1, 2, 3, 4)]
    out.append(_check("initial_quaternion", "Initial attitude quaternion on the pad", "section 2.2.7, Table 2.1",
                      [0.3594, -0.6089, -0.3625, 0.6072], q0, "-", 1e-4, rel=False))
    v0 = [float(nom[f"vehicle.v_eci_{a}"][0]) for a in "xyz"]
    out.append(_check("initial_velocity_eci_ftps", "Initial ECI velocity (Earth rotation)", "Table 2.1",
                      [1340.65, -6.41, 0.0], v0, "ft/s", 0.01, rel=False))
    progress("Appendix C linearisation at 60 s of the rigid ascent ...")
    from analysis import linearize as lin
    op = operating_point(60.0, "rigid")
    t31 = lin.table31(op)
    ref31 = {"Iy_slugft2": 2.186e8, "m_slug": 38_901.0, "Tc_lbf": 2.361e6, "V_ftps": 1347.0,
             "C_N_alpha_per_rad": 0.1465 * 57.29578, "N_alpha_lbf_per_rad": 686_819.0, "M_alpha_per_s2": 0.3807,
             "M_delta_per_s2": 0.5726, "x_cg_ft": 53.19, "x_cp_ft": 121.2}
    got31 = {k: t31[k] for k in ref31}
    worst_k = max(ref31, key=lambda k: abs(got31[k] - ref31[k]) / abs(ref31[k]))
    worst = abs(got31[worst_k] - ref31[worst_k]) / abs(ref31[worst_k])
    out.append(_check("table31_from_trajectory", "Table 3.1 at 60 s from our own rigid trajectory, through the "
                      "reduced pitch model C.30 of the Appendix C linearisation", "Table 3.1, eq C.30", ref31, got31,
                      "slug*ft^2, slug, lbf, ft/s, 1/rad, lbf/rad, 1/s^2, 1/s^2, ft, ft",
                      status="pass" if worst <= 0.03 else "fail",
                      note=f"largest relative difference {worst:.4f} ({worst_k}); tolerance 0.03, as the reference "
                           "trajectory is itself fitted (docs/reference_data.md). C_N_alpha: Table 3.1's 0.1465 is "
                           "per degree"))
    cmp = lin.compare(op)
    out.append(_check("linearization_analytic_vs_numerical", "Appendix C analytic linearisation (C.18-C.29) against "
                      "central differences of the vehicle component, at 60 s", "Appendix C", "agree",
                      {"A_relative_frobenius": cmp["A_relative_frobenius"],
                       "B_relative_frobenius": cmp["B_relative_frobenius"],
                       "A_max_scaled_difference": cmp["A_max_scaled_difference"],
                       "A_worst_entry": list(cmp["A_worst_entry"])}, "-",
                      status="pass" if max(cmp["A_relative_frobenius"], cmp["B_relative_frobenius"]) < 1e-3 else "fail",
                      note="bound 1e-3 on the relative Frobenius norm of the difference; the largest single "
                           "difference is du/dt by u (drag against speed), which Appendix C leaves out"))
    out.append(_check("nominal_max_qbar_psf", "Maximum dynamic pressure of the nominal ascent", "section 1.3",
                      800.0, o["max_qbar_psf"], "psf", 0.15, note=f"at {o['t_max_qbar_s']:.1f} s; the reference says "
                      "'approximately 800 psf'"))
    out.append(_check("nominal_mach_120s", "Mach number at 120 s", "section 1.3", 4.5, o["mach_120s"], "-", 0.03))
    out.append(_check("nominal_altitude_120s_ft", "Altitude at 120 s", "section 1.3", 130_000.0, o["altitude_120s_ft"],
                      "ft", 0.03))
    out.append(_check("nominal_launch_azimuth_deg", "Launch azimuth for the 51.6 deg ISS orbit", "section 2.4, Fig 2.6",
                      42.0, o["launch_azimuth_deg"], "deg", 0.03, note="the reference says 'about 42 deg'"))
    out.append(_check("nominal_roll_maneuver_deg", "Roll maneuver of the transition turn", "section 2.4, Fig 2.8",
                      48.0, o["roll_maneuver_deg"], "deg", 0.03, note="the reference says '48 deg'; 90 - azimuth"))
    progress("roll drift, baseline (in-process) ...")
    rdr = run("roll-drift", stop_time=75.0)
    k = rdr["vehicle.thrust"] * rdr["vehicle.x_cg"] / rdr["vehicle.Iyy"]
    crit = np.array([rd.q4e_critical(v) for v in k * 1.5023**2 / 1.3484])
    bad = (np.abs(rdr["controller.q4e"]) < crit) & (rdr.time > 30.0)
    t_lin = float(rdr.time[np.flatnonzero(bad)[0]]) if bad.any() else None
    q2e, q3e = rdr["controller.q2e"], rdr["controller.q3e"]
    pointing = np.degrees(np.arccos(np.clip(1 - 2 * (q2e**2 + q3e**2), -1, 1)))
    dv = (pointing > 5.0) & (rdr.time > 30.0)
    t_nl = float(rdr.time[np.flatnonzero(dv)[0]]) if dv.any() else None
    if out_dir is not None:
        _plot_onset(Path(out_dir) / "rolldrift_onset.png", rdr.time, np.abs(rdr["controller.q4e"]), crit, t_lin, t_nl)
    out.append(_check("rolldrift_onset_linear_s", "Time q4e first falls below the 4.11 bound (B from the model)",
                      "eqs 4.11, Figures 4.1-4.3", "slightly after 60 s", t_lin, "s", status="reported",
                      note="the roll-drift scenario's drift profile sets this time (docs/decisions.md 15)"))
    out.append(_check("rolldrift_onset_nonlinear_s", "Time the nonlinear baseline diverges (pointing error past 5 deg)",
                      "Figures 4.1-4.3", t_lin, t_nl, "s", tol=5.0, rel=False,
                      note="the reference: divergence within 5 s of the linear onset"))
    progress("roll drift with the modified command (in-process) ...")
    mc = run("roll-drift-modified-command")
    d = trajectory_distance(mc, nom)
    out.append(_check("modified_command_max_deviation_ft", "Largest distance of the modified-command trajectory "
                      "(no roll control) from the nominal one (baseline law, with RCS)", "Figure 4.32",
                      "a few hundred ft", float(d.max()), "ft", status="reported",
                      note=f"{float(d[np.searchsorted(nom.time, 60.0)]):.0f} ft at 60 s, "
                           f"{100 * float(d.max()) / _distance_flown(nom):.2f} % of the distance flown from the pad: "
                           "'identical' at the scale of Figure 4.32, but more than a few hundred ft read strictly. "
                           "docs/decisions.md 29 accounts for it: the nominal's 47 deg roll maneuver with the "
                           "body-axis pitch integral, and the 0.02 ft lateral cg offset of the reference data"))
    progress("the same law with the RCS working (in-process) ...")
    same = run("nominal", overrides={"controller": {"mode": 1}})
    d1 = trajectory_distance(mc, same)
    out.append(_check("modified_command_vs_rcs_ft", "Largest distance of the modified-command trajectory with the "
                      "RCS failed from the same law's with the RCS working", "Figure 4.32", "a few hundred ft",
                      float(d1.max()), "ft", status="pass" if d1.max() < 500 else "fail",
                      note="what the uncontrolled roll itself does to the trajectory; bound 500 ft"))
    if out_dir is not None:
        _plot_fig432(Path(out_dir) / "fig432_trajectories.png",
                     {"nominal, baseline law, RCS": nom, "modified command, RCS failed": mc,
                      "modified command, RCS working": same}, float(nom["guidance.launch_azimuth"][-1]))
    return out


def validate(out_dir: Path, progress=print) -> list:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    checks = linear_checks(progress, out_dir) + nonlinear_checks(progress, out_dir)
    tmp = out_dir / "validation.json.part"
    tmp.write_text(json.dumps(checks, indent=2, default=float) + "\n")
    tmp.replace(out_dir / "validation.json")
    (out_dir / "validation.md").write_text(markdown(checks))
    return checks


def markdown(checks: list) -> str:
    count = {s: sum(c["status"] == s for c in checks) for s in ("pass", "fail", "reported", "not_implemented")}
    lines = ["# Validation against the dissertation", "",
             f"{count['pass']} pass, {count['fail']} fail, {count['reported']} reported, "
             f"{count['not_implemented']} not implemented.", "",
             "| id | source | reference | value | unit | tolerance | status |", "|---|---|---|---|---|---|---|"]
    for c in checks:
        lines.append(f"| `{c['id']}` | {c['source']} | {_short(c['reference'])} | {_short(c['value'])} | {c['unit']} | "
                     f"{c['tolerance'] or ''} | **{c['status']}** |")
    lines += ["", "![roll drift onset](rolldrift_onset.png)", "",
              "![trajectories with and without roll control, Figure 4.32](fig432_trajectories.png)", "",
              "![mu bounds, Figure 3.21](mu.png)", "",
              "The other analyses draw their own figures: `aresi analyze impulse|loci|linearize|hoelkner|rolldrift|mu`.",
              "", "## Notes", ""]
    lines += [f"- `{c['id']}`: {c['description']}. {c['note']}" for c in checks if c["note"]]
    return "\n".join(lines) + "\n"


def _short(x) -> str:
    if x is None:
        return ""
    if isinstance(x, float):
        return f"{x:.6g}"
    if isinstance(x, dict):
        return ", ".join(f"{k}: {_short(v)}" for k, v in x.items() if k != "all")
    if isinstance(x, list):
        return "[" + ", ".join(_short(v) for v in x) + "]"
    return str(x)
