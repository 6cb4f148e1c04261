"""The checks of the linear analyses (chapters 3-5): transfer functions, loops, mu, roll drift, M2."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from aresi_cosim.analysis import pitch_plane as pp
from aresi_cosim.analysis import rolldrift as rd

from ..linear import operating_point
from ..mu import mu_bounds, mu_coarse_peaks
from .common import check, claim, cplx, matched, zpk


def _our_b() -> float:
    """B of 4.10 with K = M_delta of the Appendix C linearisation of our rigid ascent at 60 s."""
    from aresi_cosim.analysis import linearize as lin
    t31 = lin.table31(operating_point(60.0, "rigid"))
    return rd.criterion_B(t31["M_delta_per_s2"], 1.0, 1.0, rd.TABLE_4_1["Kp"], rd.TABLE_4_1["Kd"])



def _rigid_tf_checks() -> list:
    """The rigid pitch transfer function 3.35 from Table 3.1."""
    out = []
    z, p, k = zpk(pp.rigid_pitch_tf())
    ref_p, ref_z = [-0.6330, 0.6005, 0.01942], [-0.04309]
    out.append(check("rigid_tf_t60_poles", "Rigid pitch transfer function poles from Table 3.1", "eq 3.35",
                      ref_p, [float(v.real) for v in matched(p, ref_p)], "1/s", 2e-3))
    out.append(check("rigid_tf_t60_zeros", "Rigid pitch transfer function zero", "eq 3.35", ref_z,
                      [float(v.real) for v in matched(z, ref_z)], "1/s", 2e-3))
    out.append(check("rigid_tf_t60_gain", "Rigid pitch transfer function gain", "eq 3.35", 0.5726, float(k),
                      "1/s^2", 1e-3))
    return out


def _flex_tf_and_loop_checks() -> list:
    """The flexible transfer function 3.41, the PD loop with and without the NMP filters, margins."""
    out = []
    g = pp.rigid_pitch_tf() + pp.flex_tf(pp.TABLE_3_1.Tc, "pitch")
    z, p, k = zpk(g)
    ref_z, ref_p = pp.EQ_3_41_ZEROS, pp.EQ_3_41_POLES
    mz, mp = matched(z, ref_z), matched(p, ref_p)
    out.append(check("flex_tf_t60_poles", "Flexible pitch transfer function poles (rigid + 3 bending modes)",
                      "eq 3.41", cplx(ref_p), cplx(mp), "1/s",
                      status="pass" if all(abs(a - b) <= max(0.02 * abs(b), 5e-4) for a, b in zip(mp, ref_p))
                      else "fail", note="each root within 2 % (or 0.0005 for the 0.019 printed with 2 digits)"))
    out.append(check("flex_tf_t60_zeros", "Flexible pitch transfer function zeros", "eq 3.41", cplx(ref_z),
                      cplx(mz), "1/s", status="pass" if all(abs(a - b) <= 0.02 * abs(b) for a, b in zip(mz, ref_z))
                      else "fail", note="each root within 2 %"))
    out.append(check("flex_tf_t60_gain", "Flexible pitch transfer function gain", "eq 3.41", pp.EQ_3_41_GAIN, float(k),
                      "1/s^2", 0.02))
    nof = pp.closed_loop_poles(pp.loop_tf(g, filters=False))
    withf = pp.closed_loop_poles(pp.loop_tf(g, filters=True))
    bad = sorted(round(float(v.imag), 2) for v in nof if v.real > 0 and v.imag > 1)
    out.append(check("pd_no_filters_max_real_pole", "PD loop without the NMP filters: largest closed-loop real "
                      "part (bending modes 1 and 3 unstable)", "Figure 3.9, section 3.4", "> 0",
                      float(max(nof.real)), "1/s", status="pass" if max(nof.real) > 0 and len(bad) == 2 else "fail",
                      note=f"unstable poles at {bad} rad/s (modes 1 and 3 near 6 and 27 rad/s)"))
    out.append(check("pd_nmp_max_real_pole", "PD loop with the NMP filters 3.42-3.43: largest closed-loop real part",
                      "Figure 3.10, eqs 3.42-3.43", "< 0", float(max(withf.real)), "1/s",
                      status="pass" if max(withf.real) < 0 else "fail"))
    m = pp.all_margins(pp.loop_tf(g, filters=True))
    low = int(np.argmin(m["phase_crossover_rad_s"]))
    pm0 = int(np.argmin(m["gain_crossover_rad_s"]))
    gm, pm = m["gain_margins_db"][low], m["phase_margins_deg"][pm0]
    out.append(check("margins_pd_nmp_t60", "Rigid-body gain and phase margins of the filtered PD loop", "section 3.5",
                      {"gain_margin_db": 6.0, "phase_margin_deg": 30.0},
                      {"gain_margin_db": gm, "at_rad_s": m["phase_crossover_rad_s"][low],
                       "phase_margin_deg": pm, "all": m}, "dB, deg", status=claim(abs(gm) >= 6.0 and pm >= 30.0),
                      note=f"the dissertation says the design meets +-6 dB and 30 deg; its own data say otherwise: "
                           f"the Table 4.1 gains with the filters 3.42-3.43 on the Table 3.1 plant and the modes of "
                           f"Tables 3.2-3.3 (the printed numbers alone, nothing of our model in them) give a gain "
                           f"margin of {gm:.2f} dB at {m['phase_crossover_rad_s'][low]:.3f} rad/s (against 6 dB) and a "
                           f"phase margin of {pm:.1f} deg (against 30 deg). Not reproduced: a statement of the reference "
                           "that its tables contradict, not a fault of the model (DESIGN.md)"))
    # the loop every flight runs: the same PD law and filters plus the pitch integral (Kiy)
    ki = pp.flown_pitch_integral_gain()
    flown = pp.loop_tf(g, filters=True, ki=ki)
    mf = pp.all_margins(flown)
    lowf = int(np.argmin(mf["phase_crossover_rad_s"]))
    pmf = int(np.argmin(mf["gain_crossover_rad_s"]))
    polesf = pp.closed_loop_poles(flown)
    slow = lambda poles: float(max(v.real for v in poles if v.real < 0 and abs(v.imag) < 1.0))  # noqa: E731
    out.append(check("margins_flown_loop_t60", f"Gain and phase margins of the loop as flown (PD, filters and the "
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
    from aresi_cosim.analysis import hoelkner as hk
    from aresi_cosim.analysis import robust as rb
    wts = [c for *_, c in rb.bending_weights()]
    ref_w = [(-0.002111, -2.681), (0.003789, 11.31), (-0.01149, -65.53)]
    out.append(check("bending_weights_3_51", "Bending-frequency weights W_i = w1 s + w0 of the three pitch modes",
                      "eqs 3.49, 3.51a-c", ref_w, [list(c) for c in wts], "s, 1", 2e-3,
                      note="3.49 needs the squared nominal frequency in its constant term (DESIGN.md); with it "
                           "3.51a-c are reproduced"))
    cover = rb.weight_coverage()
    out.append(check("weight_covers_samples_3_17", "The rigid multiplicative weight |W_I| of eq 3.45 against the "
                      "envelope of the relative errors of 50 plants dispersed by Table 3.4", "Figure 3.17, eq 3.45",
                      "covers every sample at every frequency", cover, "-, rad/s",
                      status=claim(cover["fraction_below"] == 0.0),
                      note=f"false on the reference's own data: the printed weight 3.45 lies below the envelope of "
                           f"Table 3.4's dispersions at {100 * cover['fraction_below']:.0f} % of 400 frequencies "
                           f"(0.01-100 rad/s), down to {cover['worst_ratio']:.2f} of it at "
                           f"{cover['w_worst_rad_s']:.2f} rad/s; near DC {cover['w_i_dc']:.3f} against "
                           f"{cover['envelope_dc']:.3f}. Figure 3.17 draws the weight above its samples; with Table "
                           "3.4's ranges drawn uniformly (seed 0) the printed weight does not cover them, so mu_peak "
                           "under-states the rigid uncertainty. A weight fitted here to cover the samples (robust."
                           "fit_w_i) moves mu_peak's bending peak only to 1.028 (mu_peak's note): the peak is set by "
                           "the bending part"))
    progress("mu bounds (under a minute) ...")
    mu = mu_bounds()
    if out_dir is not None:
        rb.plot_mu(mu, Path(out_dir) / "mu.png")
    out.append(check("mu_peak", "Peak of mixed mu (rigid multiplicative W_I of 3.45, complex; bending frequencies "
                      "+-10 %, real)", "Figure 3.21, eqs 3.44-3.53", rb.MU_REFERENCE, mu["peak_upper"], "-",
                      status=claim(mu["peak_upper"] < 1.0 and abs(mu["peak_upper"] / rb.MU_REFERENCE - 1) <= 0.05),
                      note=f"the reference's claim (robustly stable, a peak of {rb.MU_REFERENCE}) is met when the "
                           f"upper bound is below 1 and within 5 % of {rb.MU_REFERENCE}. Upper bound (slycot AB13MD) "
                           f"{mu['peak_upper']:.4f} at {mu['w_peak_upper']:.3f} rad/s; the "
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
    progress("mu on coarse grids ...")
    coarse = mu_coarse_peaks()
    band = rb.band_above(mu["w"], mu["upper"], rb.MU_REFERENCE)
    lo, hi = min(p for p, _ in coarse.values()), max(p for p, _ in coarse.values())
    out.append(check("mu_coarse_grid_peak", "Peak of mixed mu read off plain log grids of 50-200 points over "
                      "0.01-100 rad/s, beside the refined dense grid of mu_peak", "Figure 3.21", rb.MU_REFERENCE,
                      {"dense": mu["peak_upper"], **{f"grid_{n}": p for n, (p, _) in coarse.items()},
                       "band_above_reference_rad_s": band}, "-, rad/s", status="reported",
                      note=f"the plain grids give {lo:.3f} to {hi:.3f} (at "
                           f"{', '.join(f'{w:.2f}' for _, w in coarse.values())} rad/s): they miss the bending peak, "
                           f"{mu['peak_upper']:.4f} at {mu['w_peak_upper']:.2f} rad/s on the dense grid, which lies "
                           f"above the reference's {rb.MU_REFERENCE} over only {band:.3f} rad/s. The reference's value "
                           "is neither the dense peak nor what these grids give; a grid that met the flank of that "
                           "narrow peak would report a value between the two, which may be how a single-grid study "
                           "read 0.8858 where mu exceeds 1; the dissertation does not say which grid it used."))
    ki = pp.flown_pitch_integral_gain()
    progress("mu of the loop as flown (under a minute) ...")
    muf = mu_bounds(ki)
    out.append(check("mu_peak_flown_loop", f"Peak of mixed mu of the loop as flown (the PD law, the NMP filters and "
                      f"the pitch integral Kiy = {ki:g} /s), the uncertainty of mu_peak", "eqs 3.44-3.53, 2.47b",
                      mu["peak_upper"], muf["peak_upper"], "-", status="reported",
                      note=f"reference column: the PD loop's upper bound; the flown loop's upper bound "
                           f"{muf['peak_upper']:.4f} at {muf['w_peak_upper']:.3f} rad/s, lower bound "
                           f"{muf['peak_lower']:.4f} at {muf['w_peak_lower']:.3f} rad/s: the same bending peak, the "
                           "integral acts far below it"))
    shifts = {"pd": rb.exact_frequency_shifts(), "flown": rb.exact_frequency_shifts(ki=ki)}
    stable = all(v["exact_worst_real_part_1_s"] < 0 and v["exact_with_rigid_samples_worst_real_part_1_s"] < 0
                 for v in shifts.values())
    out.append(check("mu_exact_frequency_shifts", "Worst closed-loop real part with the bending frequencies moved "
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
    out.append(check("drift_minimum_steady_drift_ratio", "Steady drift ratio Z_dot/V_w for a step wind with the "
                      "drift-minimum gains (Table 4.1 K1, K2; K3 from 3.28)", "eqs 3.24-3.28", "|ratio| < 1", ratio,
                      "-", status="pass" if -1.0 < ratio < 0.0 else "fail",
                      note=f"K3 = {k3:.4f}; with any other stable gains the ratio is -1 (3.24, tested). 3.26 as "
                           "printed gives -1/(1+C) = "
                           f"{-1 / (1 + hk.c_326((*pp.TABLE_4_1_GAINS, k3))):.5f}; its denominator should be "
                           "K2 (Tc M_alpha + M_delta N_alpha), which gives the simulated value"))
    return out


def _hoelkner_checks() -> list:
    """The load-minimum choice K1 = 0 and its instability (3.33), and LQR gains (3.34), on the model 3.11
    with the Table 3.1 numbers."""
    import scipy.linalg

    from aresi_cosim.analysis import hoelkner as hk
    p = pp.TABLE_3_1
    out = []
    # 3.33 presumes M_delta K3 > M_alpha, the condition 3.27 states for a stable loop; the grid covers
    # both sides of it, and B0 of 3.33 is compared with the state space's own constant coefficient
    grid = [(float(k2), float(k3)) for k2 in np.linspace(0.0, 10.0, 41) for k3 in np.linspace(-2.0, 6.0, 81)]
    above, below, worst_b0 = [], [], 0.0
    for k2, k3 in grid:
        a = hk.closed_loop((0.0, k2, k3)).A
        c0 = float(np.real(np.poly(a))[-1])
        b0 = -p.F_minus_D_over_m * p.m / (p.m * p.V) * (p.M_delta * k3 - p.M_alpha)
        worst_b0 = max(worst_b0, abs(c0 - b0) / max(abs(b0), 1e-12))
        (above if p.M_delta * k3 > p.M_alpha else below).append((float(max(np.linalg.eigvals(a).real)), k2, k3, b0))
    stable_above = [r for r in above if r[0] < 0]
    stable_below = [r for r in below if r[0] < 0]
    least = min(above)
    value = {"grid_points_above": len(above), "stable_above": len(stable_above),
             "least_unstable_above": {"max_real_part_1_s": least[0], "K2": least[1], "K3": least[2], "B0": least[3]},
             "all_B0_negative_above": all(r[3] < 0 for r in above), "B0_vs_characteristic_polynomial_rel": worst_b0,
             "grid_points_below": len(below), "stable_below": len(stable_below)}
    if stable_below:
        best = min(stable_below)
        value["most_stable_below"] = {"max_real_part_1_s": best[0], "K2": best[1], "K3": best[2]}
    holds = not stable_above and value["all_B0_negative_above"] and worst_b0 < 1e-9
    out.append(check("load_minimum_unstable_3_33", "The load-minimum choice K1 = 0: the closed loop 3.11 under 3.16 "
                      "is unstable, B0 of 3.33 negative (K2 0-10 s, K3 -2 to 6)", "eqs 3.31-3.33",
                      "unstable for every K2, K3 with M_delta K3 > M_alpha", value, "1/s, s, -", status=claim(holds),
                      note=f"{len(above)} grid points with M_delta K3 > M_alpha (K3 > {p.M_alpha / p.M_delta:.4f}): "
                           f"{len(stable_above)} stable; the least unstable has a real pole at {least[0]:+.4f} /s "
                           f"(K2 {least[1]:g} s, K3 {least[2]:g}). B0 of 3.33 equals the constant coefficient of the "
                           f"closed loop's characteristic polynomial to {worst_b0:.1e}. Below that K3, which 3.33 "
                           f"leaves aside, B0 > 0 and {len(stable_below)} of {len(below)} points are stable (the slow "
                           "pole then barely in the left half-plane)"
                           + (f", the most stable at {value['most_stable_below']['max_real_part_1_s']:+.4f} /s "
                              f"(K2 {value['most_stable_below']['K2']:g} s, K3 {value['most_stable_below']['K3']:g})"
                              if stable_below else "")
                           + ": 'the closed-loop system with K1 = 0 is unstable' holds under 3.33's own premise"))
    k, az, bz = hk.lqr_gains()
    q = np.eye(3)
    # an independent solve of the Riccati equation of 3.34 (R = 1): K = B' P
    pare = scipy.linalg.solve_continuous_are(az, bz[:, None], q, np.array([[1.0]]))
    k_are = bz @ pare
    acl = az - np.outer(bz, k)
    kd_pd = pp.TABLE_4_1_GAINS

    def cost(gain):
        """The integral of x'Qx + delta^2 from x0 ~ (0, I), trace of the closed loop's Lyapunov solution."""
        a = az - np.outer(bz, gain)
        if max(np.linalg.eigvals(a).real) >= 0:
            return math.inf
        return float(np.trace(scipy.linalg.solve_continuous_lyapunov(a.T, -(q + np.outer(gain, gain)))))
    j_lqr, j_pd = cost(np.array(k)), cost(np.array([kd_pd[0], kd_pd[1], 0.0]))
    worst = float(max(np.linalg.eigvals(acl).real))
    ratio = hk.steady_drift_ratio(k)
    k_rel = float(np.max(np.abs(np.array(k) - k_are)) / np.max(np.abs(k_are)))
    holds = worst < 0 and k_rel < 1e-6 and j_lqr <= j_pd
    out.append(check("lqr_gains_3_34", "Full-state gains (K1, K2, K3) from the LQR problem 3.34, x = (theta, "
                      "theta_dot, alpha), Q = I, on the Table 3.1 plant", "eq 3.34",
                      "a stabilising set of (K1, K2, K3)",
                      {"K1_K2_K3": list(k), "riccati_solve_rel": k_rel, "max_real_part_1_s": worst,
                       "cost_lqr": j_lqr, "cost_table41_pd": j_pd, "steady_drift_ratio": ratio}, "-, s, -",
                      status=claim(holds),
                      note=f"K = ({k[0]:.4f}, {k[1]:.4f} s, {k[2]:.4f}) from python-control's lqr, the same as "
                           f"scipy's Riccati solve to {k_rel:.1e}; the closed loop's slowest real part {worst:+.4f} /s. "
                           f"Its cost from unit initial states is {j_lqr:.3f} against {j_pd:.3f} for the Table 4.1 PD "
                           f"gains (K3 = 0). The dissertation prints no Q and no gains ([43] holds its results): the "
                           f"claim checked is that 3.34 gives stabilising gains. They do not meet the drift-minimum "
                           f"condition: the steady drift for a step wind is {ratio:.3f} V_w (3.24)"))
    return out


def _roll_drift_checks() -> list:
    """The roll-drift criterion 4.10-4.11, the Table 4.3 loci and the 4.34 gamma bound."""
    out = []
    t41 = rd.TABLE_4_1
    b = rd.criterion_B(t41["T"], t41["l"], t41["I"], t41["Kp"], t41["Kd"])
    our_b = _our_b()
    out.append(check("rolldrift_B_t60", "Roll-drift stability parameter B = K Kd^2/Kp, K = T l / I, Table 4.1",
                      "eq 4.10, Table 4.1", 0.9595, b, "-", 2e-3,
                      note=f"from Table 4.1 as printed (l = 53 ft); with l = x_cg = 53.19 ft of Table 3.1 it is "
                           f"{rd.criterion_B(t41['T'], 53.19, t41['I'], t41['Kp'], t41['Kd']):.4f}; from our own model "
                           "at 60 s (K = M_delta of the Appendix C linearisation of the rigid ascent) it is "
                           f"{our_b:.4f}, {100 * (our_b / 0.9595 - 1):+.2f} % from the reference"))
    out.append(check("rolldrift_q4e_critical_t60", "Critical q4e of the 4.11 criterion at the reference B",
                      "eq 4.11", 0.6294, rd.q4e_critical(0.9595), "-", 2e-4,
                      note=f"a consistency check of our solve of 4.11 against the reference's arithmetic at its own "
                           f"B. With our B = {b:.4f}: {rd.q4e_critical(b):.4f}, a roll error of "
                           f"{2 * math.degrees(math.acos(rd.q4e_critical(b))):.1f} deg (reference: about 102 deg)"))
    par = rd.table43_params_from(operating_point(60.0, "rigid"))
    loci = rd.table43_loci(par, gains=np.array([1.0]))
    g4 = rd.table43_loci(par, gains=np.array([1.0]), gamma=4.0, gamma_yaw=1.0)[3]["max_real_k1"]
    ok = loci[1]["max_real_k1"] < 0 and loci[2]["max_real_k1"] < 0 and loci[3]["max_real_k1"] > 0 and g4 < 0
    out.append(check("table43_root_loci", "Table 4.3 cases at the nominal loop gain: largest closed-loop real part "
                      "(E.7; 4.6 without aerodynamics)", "Table 4.3, Figures 4.6-4.8, 4.33, Appendix E",
                      {"case1": "< 0", "case2": "< 0", "case3": "> 0 (unstable)", "case3_gamma4": "< 0"},
                      {"case1": loci[1]["max_real_k1"], "case2": loci[2]["max_real_k1"], "case3": loci[3]["max_real_k1"],
                       "case3_gamma4": g4}, "1/s", status="pass" if ok else "fail",
                      note="coefficients from our rigid trajectory at 60 s (analysis.linearize), the vehicle "
                           "taken as aerodynamically axisymmetric; E.7 prints +2 g_x in the w row where E.2 has "
                           "-g_x theta, and E.7's sign is the physical one. case3_gamma4 multiplies the pitch "
                           "channel's derivative gain alone by 4, as Figure 4.33's caption says (both channels: "
                           f"{rd.table43_loci(par, gains=np.array([1.0]), gamma=4.0)[3]['max_real_k1']:+.4f} 1/s)"))
    q4e2 = loci[2]["q4e"]
    bound = rd.gamma_bound(q4e2, par["m_delta"], t41["Kp"], t41["Kd"])
    g2 = rd.smallest_stabilising_gamma(par, 2)
    g3 = rd.smallest_stabilising_gamma(par, 3)
    out.append(check("rolldrift_gamma_bound", "The 4.34 bound on gamma at Table 4.3 case 2 (q4e = 0.766) against the "
                      "smallest gamma that stabilises E.7", "eqs 4.30-4.34, Figure 4.33", bound,
                      {"case2_no_aero": g2, "case3_aero": g3}, "-",
                      status="pass" if abs(g2 - bound) <= 1e-4 * bound and g3 < 4.0 else "fail",
                      note=f"a consistency check: 4.34 is the closed form of the boundary the bisection finds, so the "
                           f"two agree by construction. 4.34 from 4.6 gives {bound:.4f}; bisection on the eigenvalues "
                           f"of 4.6 gives {g2:.4f}. "
                           f"With the aerodynamics of case 3 the bound is higher, {g3:.4f}, and gamma = 4 "
                           "(Figure 4.33) is above it. Along the nonlinear roll-drift run the bound is checked in "
                           "tests/system/test_roll_drift.py (gamma 1.2 fails, 4 holds)"))
    return out


def _oscillation_checks() -> list:
    """The steady oscillation M2 of Table 5.2."""
    out = []
    t51 = rd.TABLE_5_1
    m2 = rd.oscillation_m2(t51["a"], t51["p"], t51["Kp_hat"], t51["Kd_hat"])
    ref = {"c1": 0.7768, "omega": 0.6994, "tau": -1.3963, "R": 0.05979, "R_hat": 0.08348}
    ok = all(abs(m2[k] - v) <= 5e-4 * abs(v) + 5e-5 for k, v in ref.items())
    out.append(check("oscillation_m2", "Steady oscillation M2 from the quartic 5.14 and the constants 5.13",
                      "Table 5.2, eqs 5.13-5.14", {**ref, "c4": 0.6242, "theta_deg": -36.90},
                      {**{k: m2[k] for k in ("c1", "omega", "tau", "R", "R_hat")}, "c4": -m2["c4"],
                       "c4_5_13b_as_printed": m2["c4"], "theta_deg": m2["theta_deg"]}, "rad, rad/s, deg",
                      status="pass" if ok else "fail",
                      note="c1, omega, tau, R, R_hat checked to the printed digits. 5.13b as printed gives c4 = "
                           f"{m2['c4']:.4f}; the body flown from that state leaves M2 at once, and from q4 = "
                           f"{-m2['c4']:.4f} it stays on it (tests/aresi/test_axisym_command.py), so 5.13b's sign is "
                           "the misprint and Table 5.2's positive sign the right one. Its 0.6242 is off in the third "
                           f"digit: |c4| = sqrt(1 - c1^2 - R^2) = {math.sqrt(1 - m2['c1']**2 - m2['R']**2):.4f}, the "
                           f"q4 of Table 5.3. theta = {m2['theta_deg']:.2f} deg of 5.13e against the printed -36.90"))
    return out


def linear_checks(progress=print, out_dir: Path | None = None) -> list:
    return [*_rigid_tf_checks(), *_flex_tf_and_loop_checks(), *_robust_and_wind_checks(progress, out_dir),
            *_hoelkner_checks(), *_roll_drift_checks(), *_oscillation_checks()]

