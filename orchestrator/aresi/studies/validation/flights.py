"""The checks that fly the nonlinear ascent: initial state, Table 3.1 from the trajectory, the envelope,
roll drift and the modified command."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aresi_cosim.analysis import rolldrift as rd

from ..linear import operating_point
from .common import check, claim, matched, zpk
from .vehicle import vehicle_checks


# "identical" trajectories (section 4.4): within this fraction of the distance flown from the pad,
# about a line's width at the scale of Figure 4.32 (docs/decisions.md)
IDENTICAL_FRACTION = 1e-3
# "similar" runs (section 3.5, Figures 2.19-2.23): each signal's peak and its RMS difference within this
# fraction of the rigid run's (docs/decisions.md)
SIMILAR_FRACTION = 0.2


def _figure_signals(res) -> dict:
    """The signals of Figures 2.19-2.23, one array of columns each (deg/s, deg, -, -, deg)."""
    from ...runs.plots import euler_unwrapped_deg
    quat = np.column_stack([res[f"vehicle.q{k}"] for k in (1, 2, 3, 4)])
    return {"2.19 body rates p, q, r (deg/s)": np.degrees(np.column_stack([res[f"vehicle.{a}"] for a in "pqr"])),
            "2.20 Euler angles (deg)": euler_unwrapped_deg(quat),
            "2.21 attitude quaternion (-)": quat,
            "2.22 attitude-error quaternion (-)": np.column_stack([res[f"controller.q{k}e"] for k in (1, 2, 3, 4)]),
            "2.23 gimbal angles delta_y, delta_z (deg)": np.degrees(np.column_stack([res[f"vehicle.delta_{a}"]
                                                                                    for a in "yz"]))}


def _flex_vs_rigid(nom) -> dict:
    """Section 3.5: the flexible vehicle with the NMP filters (the nominal) flown beside the rigid one
    without them (chapter 2's vehicle), signal by signal of Figures 2.19-2.23."""
    from ...runs.outcomes import nominal_outcomes, trajectory_distance
    from ...runs.runner import run
    rig = run("rigid", backend="inprocess")
    flex_s, rig_s = _figure_signals(nom), _figure_signals(rig)
    figures, worst = {}, ("", 0.0)
    for name, f in flex_s.items():
        r = rig_s[name]
        peak_f, peak_r = np.abs(f).max(axis=0), np.abs(r).max(axis=0)
        rms_r = np.sqrt((r ** 2).mean(axis=0))
        peak_rel = np.abs(peak_f / peak_r - 1.0)
        rms_rel = np.sqrt(((f - r) ** 2).mean(axis=0)) / rms_r
        figures[name] = {"peak_flexible": peak_f.tolist(), "peak_rigid": peak_r.tolist(),
                         "peak_rel": peak_rel.tolist(), "rms_difference_rel": rms_rel.tolist()}
        here = float(max(peak_rel.max(), rms_rel.max()))
        if here > worst[1]:
            worst = (name, here)
    loc = {"flexible": nominal_outcomes(nom)["t_loss_of_control_s"], "rigid": nominal_outcomes(rig)["t_loss_of_control_s"]}
    eta = np.abs(np.column_stack([nom[f"flex.eta_{k}"] for k in range(1, 7)]))
    late = nom.time >= nom.time[-1] - 20.0
    bending = {"largest": float(eta.max()), "largest_last_20_s": float(eta[late].max())}
    holds = loc["flexible"] is None and loc["rigid"] is None and worst[1] <= SIMILAR_FRACTION
    gimbal = figures["2.23 gimbal angles delta_y, delta_z (deg)"]
    t_apart = float(nom.time[int(np.argmax(np.abs(nom["vehicle.delta_y"] - rig["vehicle.delta_y"])))])
    eta_unit = nom.units.get("flex.eta_1", "1")
    eta_unit = "" if eta_unit in ("1", "-") else f" {eta_unit}"
    return check("flex_vs_rigid_nonlinear_3_5", "Section 3.5: the flexible vehicle with the NMP filters flown "
                 "nonlinearly (the nominal) beside the rigid vehicle without them (Figures 2.19-2.23)", "section 3.5, "
                 "Figures 2.19-2.23", f"similar (each signal's peak and RMS difference within "
                 f"{100 * SIMILAR_FRACTION:g} % of the rigid run's)",
                 {"figures": figures, "loss_of_control_s": loc, "bending_coordinates": bending,
                  "trajectory_distance_ft": float(trajectory_distance(nom, rig).max())}, "-, s, ft",
                 status=claim(holds),
                 note=f"both runs keep control to 120 s; the largest difference is in {worst[0]}: "
                      f"{100 * worst[1]:.1f} % (the flexible run's peak gimbal {gimbal['peak_flexible'][0]:.3f} deg "
                      f"against {gimbal['peak_rigid'][0]:.3f}; the pitch gimbals are furthest apart at {t_apart:.1f} s), and "
                      "every other figure within "
                      f"{100 * max(max(v['peak_rel'] + v['rms_difference_rel']) for k, v in figures.items() if k != worst[0]):.1f} %. "
                      f"The bending coordinates stay bounded (largest {bending['largest']:.3g}{eta_unit}, "
                      f"{bending['largest_last_20_s']:.3g}{eta_unit} in the last 20 s)")


def _reference_area_ft2() -> float:
    from aresi_cosim.components.vehicle.reference_data import ReferenceData
    return float(ReferenceData().geometry.reference_area_ft2)


def _distance_flown(res) -> float:
    """Straight-line distance from the pad at the end of a run (ft)."""
    return float(np.sqrt(sum(res[f"vehicle.pos_pad_{a}"][-1] ** 2 for a in ("up", "east", "north"))))



def _plot_onset(path: Path, t, q4e, crit, t_lin, t_nl) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ...runs.plots import save_figure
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

    from ...runs.outcomes import trajectory_distance
    from ...runs.plots import save_figure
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


def _flex_tf_from_vehicle(op, cmp) -> dict:
    """Appendix C's flexible model C.31-C.35 of our own vehicle at 60 s (the analytic linearisation of the
    rigid ascent with the six modes of the flex component's data) against eq 3.41, over the band the
    pitch loop and its bending filters act in: the frequency response, and the bending poles and
    complex zeros root by root."""
    from aresi_cosim.analysis import linearize as lin
    from aresi_cosim.analysis import pitch_plane as pp
    g = lin.pitch_tf(*lin.flexible(cmp["A_analytic"], cmp["B_analytic"], cmp["C"], op))
    num = np.poly(pp.EQ_3_41_ZEROS).real * pp.EQ_3_41_GAIN
    den = np.poly(pp.EQ_3_41_POLES).real

    def apart(lo, hi):
        w = np.geomspace(lo, hi, 400)
        ours = np.array([complex(g(1j * x)) for x in w])
        ratio = ours / (np.polyval(num, 1j * w) / np.polyval(den, 1j * w))
        mag, ph = np.abs(np.abs(ratio) - 1.0), np.degrees(np.abs(np.angle(ratio)))
        return {"magnitude_rel": float(mag.max()), "at_rad_s": float(w[mag.argmax()]), "phase_deg": float(ph.max()),
                "phase_at_rad_s": float(w[ph.argmax()])}
    band, low = apart(0.1, 40.0), apart(0.05, 0.1)
    z, p, k = zpk(g)
    ref_p = [x for x in pp.EQ_3_41_POLES if abs(np.imag(x)) > 1]
    ref_z = [x for x in pp.EQ_3_41_ZEROS if abs(np.imag(x)) > 1]
    pole_err = max(abs(abs(a) / abs(b) - 1) for a, b in zip(matched(p, ref_p), ref_p))
    zero_err = max(abs(a - b) / abs(b) for a, b in zip(matched(z, ref_z), ref_z))
    ok = band["magnitude_rel"] <= 0.05 and band["phase_deg"] <= 5.0 and pole_err <= 0.02 and zero_err <= 0.02
    return check("appendix_c_flex_model_vs_341", "Appendix C's flexible model C.31-C.35 of our own vehicle at 60 s "
                 "(2 q2e / delta_y with the six modes) against the flexible pitch transfer function 3.41",
                 "eq 3.41, Appendix C (C.31-C.35)", "agree over 0.1-40 rad/s",
                 {"band_0.1_40": band, "below_0.1": low, "bending_pole_frequency_rel": float(pole_err),
                  "complex_zero_rel": float(zero_err), "gain": float(k)}, "-, rad/s, deg",
                 status="pass" if ok else "fail",
                 note=f"over 0.1-40 rad/s the magnitude is within {100 * band['magnitude_rel']:.1f} % of 3.41's "
                      f"(largest at {band['at_rad_s']:.1f} rad/s) and the phase within {band['phase_deg']:.1f} deg; the "
                      f"bending poles' frequencies within {100 * pole_err:.3f} %, the complex zeros (the NMP pair near "
                      f"22.6 rad/s among them) within {100 * zero_err:.2f} %, the high-frequency gain {float(k):.4f} "
                      f"against 3.41's {pp.EQ_3_41_GAIN} (bounds 5 %, 5 deg, 2 %). Below 0.1 rad/s the two part by "
                      f"up to {100 * low['magnitude_rel']:.1f} % and {low['phase_deg']:.1f} deg: 3.41's rigid part is 3.35, "
                      "which drops the gravity and trajectory terms that C.31 keeps (see rigid_tf_from_vehicle_t60). "
                      "The six modes are those of the flex component (Tables 3.2-3.3); the three yaw modes leave "
                      "theta / delta_y unchanged")


def _rigid_tf_from_vehicle(op, cmp) -> dict:
    """The pitch transfer function theta/delta_y of our own vehicle at 60 s (the Appendix C linearisation
    of the rigid ascent, analytic and numerical) against 3.35, root by root."""
    from aresi_cosim.analysis import linearize as lin
    tfs = {"analytic": lin.pitch_tf(cmp["A_analytic"], cmp["B_analytic"], cmp["C"]),
           "numerical": lin.pitch_tf(lin.numerical_full(op, cmp["A_numerical"], cmp["B_numerical"])[0], cmp["B_numerical"],
                                        cmp["C"])}
    ref = {"short_period_stable": -0.6330, "short_period_unstable": 0.6005, "slow_pole": 0.01942, "zero": -0.04309,
           "gain": 0.5726}
    got = {}
    for name, g in tfs.items():
        z, p, k = zpk(g)
        poles = [float(v.real) for v in matched(p, [ref["short_period_stable"], ref["short_period_unstable"],
                                                   ref["slow_pole"]])]
        got[name] = {"short_period_stable": poles[0], "short_period_unstable": poles[1], "slow_pole": poles[2],
                     "zero": float(matched(z, [ref["zero"]])[0].real), "gain": float(k)}
    a = got["analytic"]
    diff = {key: a[key] / ref[key] - 1.0 for key in ref}
    ok = all(abs(diff[key]) <= 0.01 for key in ("short_period_stable", "short_period_unstable", "gain"))
    return check("rigid_tf_from_vehicle_t60", "Rigid pitch transfer function of our own vehicle at 60 s (Appendix C "
                 "linearisation of the rigid ascent) against 3.35", "eq 3.35, Appendix C", ref, got, "1/s, 1/s^2",
                 status="pass" if ok else "fail",
                 note="pass: the short-period poles and the gain within 1 % of 3.35 (analytic: "
                      + ", ".join(f"{key} {100 * diff[key]:+.2f} %" for key in ref)
                      + "). The slow pole and the zero are reported: 3.35 comes from 3.11, which drops the gravity "
                        "and trajectory terms that the full model keeps, and these two roots are where they act")


def _onset_checks(progress, out_dir: Path | None) -> list:
    """The roll-drift onset: the scenario's profile, and a family of profiles for the claim that does
    not depend on the profile."""
    from ..rolldrift_onset import PROFILES, profile_runs, verdict
    within = 5.0
    rows, series = profile_runs(progress=progress)
    mine = series[[p[1:] for p in PROFILES].index((-600.0, 0.0))]
    t_lin, t_nl = mine["t_linear_s"], mine["t_nonlinear_s"]
    if out_dir is not None:
        _plot_onset(Path(out_dir) / "rolldrift_onset.png", mine["time"], mine["q4e"], mine["critical"], t_lin, t_nl)
    out = [check("rolldrift_onset_linear_s", "Time q4e first falls below the 4.11 bound (B from the model), the "
                 "roll-drift scenario's profile", "eqs 4.11, Figures 4.1-4.3", "slightly after 60 s", t_lin, "s",
                 status="reported", note="the roll-drift scenario's drift profile sets this time (docs/decisions.md "
                                         "15); rolldrift_onset_profiles holds the profile-free check"),
           check("rolldrift_onset_nonlinear_s", "Time the nonlinear baseline diverges (pointing error past 5 deg), "
                 "the roll-drift scenario's profile", "Figures 4.1-4.3", t_lin, t_nl, "s", status="reported",
                 note=f"{t_nl - t_lin:+.2f} s from the linear onset; reported, not checked: the profile was chosen "
                      "to cross 4.11 near 60 s, so agreement here is by construction")]
    verdicts = [verdict(r, within) for r in rows]
    for r, v in zip(rows, verdicts):
        r["verdict"] = v
    par = rd.table43_params_from(operating_point(60.0, "rigid"))
    aero, no_aero = rd.critical_roll_error_deg(par, True), rd.critical_roll_error_deg(par, False)
    div = [r["roll_error_at_divergence_deg"] for r in rows if r["roll_error_at_divergence_deg"] is not None]
    early = [r["profile"] for r, v in zip(rows, verdicts) if v == "fails" and (r["lag_s"] or 0) < 0]
    late = [r["profile"] for r, v in zip(rows, verdicts) if v == "fails" and (r["lag_s"] or 0) > 0]
    out.append(check(
        "rolldrift_onset_profiles", f"Linear (4.11) and nonlinear onset of roll-drift instability over {len(rows)} "
        "drift profiles (disturbance torques and initial roll rates, the RCS failed)", "eq 4.11, section 4.2, "
        "Figures 4.1-4.8", f"the nonlinear divergence follows the 4.11 crossing within {within:g} s, for every "
        "profile", rows, "s, deg", status="pass" if all(v in ("holds", "open") for v in verdicts) else "reported",
        # a criterion of our own making (the dissertation states no onset time for every profile), and the
        # disagreement is explained below: reported with both sides, not a failure of the model
        note=f"holds for {verdicts.count('holds')} of {len(rows)} profiles; {verdicts.count('open')} crossed too "
             f"late to tell. Diverged before the 4.11 crossing: {', '.join(early) or 'none'}; more than {within:g} s "
             f"after: {', '.join(late) or 'none'}. The roll error at divergence spans "
             f"{min(div):.0f}-{max(div):.0f} deg; at 60 s E.7 with the aerodynamics (Table 4.3 case 3) is unstable "
             f"from a roll error of {aero:.1f} deg, 4.11 (no aerodynamics) from {no_aero:.1f} deg. So 4.11 is not "
             "an onset predictor: a slow drift diverges earlier, where the aerodynamic moment the criterion leaves "
             "out (and the dissertation's Figure 4.8 shows) already destabilises the loop, and a fast one passes "
             "the bound before the divergence has grown to 5 deg" if div else "no profile diverged"))
    return out


def _gamma4_flexible(progress) -> dict:
    """Section 4.5.1's claim for the flexible vehicle with 4 Kd and structural filters adjusted to it
    ("similar to Figures 4.34-4.37"), which the dissertation states without the filters: ours
    (analysis.filter_design) linear at 60 s and along the flight, then flown against the rigid run."""
    import control as ct

    from aresi_cosim.analysis import filter_design as fd
    from aresi_cosim.analysis import linearize as lin
    from aresi_cosim.analysis import pitch_plane as pp
    from aresi_cosim.components.controller.filters import NMP_FILTERS

    from ...runs.outcomes import nominal_outcomes, trajectory_distance
    from ...runs.runner import run
    kp, kd = pp.TABLE_4_1_GAINS
    gains = (kp, 4.0 * kd)
    g341 = pp.rigid_pitch_tf() + pp.flex_tf(pp.TABLE_3_1.Tc, "pitch")
    linear = {}
    for name, secs in (("printed_3_42_3_43", NMP_FILTERS), ("redesigned", fd.GAMMA4_SECTIONS)):
        zeta, worst = fd.loop_damping(fd.closed_loop_poles(g341, gains, secs))
        linear[name] = {"min_damping": zeta, "max_real_part_1_s": worst}
    progress("the gamma = 4 loop with the redesigned filters along the rigid ascent ...")
    along = {}
    for t in (10.0, 20.0, 40.0, 60.0, 80.0, 100.0, 115.0):
        op = operating_point(t, "rigid")
        a, b, c = lin.analytic(op)
        plant = ct.minreal(lin.pitch_tf(*lin.flexible(a, b, c, op)), tol=1e-3, verbose=False)
        along[f"{t:g}"] = fd.loop_damping(fd.closed_loop_poles(plant, gains, fd.GAMMA4_SECTIONS))[1]
    unstable = [t for t, v in along.items() if v > 0]
    progress("roll-drift-gain-adjust, rigid and flexible (in-process) ...")
    rigid = run("roll-drift-gain-adjust", backend="inprocess")
    flex = run("roll-drift-gain-adjust-flexible", backend="inprocess")
    printed = {"controller": {f"nmp{n}_{c}": getattr(sec, c) for n, sec in zip((1, 3), NMP_FILTERS)
                              for c in ("k", "b1", "b0", "a1", "a0")}}
    flex_printed = run("roll-drift-gain-adjust-flexible", overrides=printed, backend="inprocess")
    loc = {k: nominal_outcomes(r)["t_loss_of_control_s"] for k, r in
           (("rigid", rigid), ("flexible_redesigned", flex), ("flexible_printed", flex_printed))}
    before = flex.time <= (loc["flexible_redesigned"] or flex.time[-1])
    d = trajectory_distance(flex, rigid)[before]
    value = {"linear_t60": linear, "max_real_part_along_the_flight_1_s": along, "loss_of_control_s": loc,
             "distance_to_the_rigid_run_before_it_ft": float(d.max())}
    holds = loc["rigid"] is None and loc["flexible_redesigned"] is None
    return check("gamma4_flex_redesigned_filters", "Section 4.5.1: the flexible vehicle with 4 Kd and structural "
                 "filters adjusted to it flies as the rigid one (Figures 4.34-4.37)", "section 4.5.1",
                 "similar to Figures 4.34-4.37", value, "-, 1/s, s, ft", status=claim(holds),
                 note=("holds" if holds else "not reproduced") + ": the dissertation prints no adjusted filter. With "
                      "4 Kd the 3.42-3.43 filters leave the loop on 3.41 unstable (largest real part "
                      f"{linear['printed_3_42_3_43']['max_real_part_1_s']:+.2f} /s) and the flexible vehicle loses "
                      f"control at {loc['flexible_printed']:.1f} s. Our redesign of the two sections at 60 s "
                      f"(analysis.filter_design: smallest damping ratio {linear['redesigned']['min_damping']:.3f}) "
                      "keeps the loop stable there but not along the flight (unstable at "
                      f"{', '.join(unstable) or 'no time'} s of 10-115 s), and the flexible vehicle keeps control to "
                      + (f"{loc['flexible_redesigned']:.1f} s" if loc["flexible_redesigned"] else "120 s")
                      + f", within {float(d.max()):,.0f} ft of the rigid run until then; the rigid run keeps "
                      "control to 120 s. A filter for the whole flight (scheduled with the flight time, or of a "
                      "higher order than chapter 3's two sections) is what the claim would need; the dissertation "
                      "shows none")


def _wind_alpha_feedback(progress, nom) -> dict:
    """The abstract's claim for angle-of-attack feedback in a large wind, flown: the design wind with and
    without K_alpha = 0.5, with its gust and without it."""
    from ...runs.outcomes import in_flight, trajectory_distance
    from ...runs.results import summary_of
    from ...runs.runner import run
    keys = ("max_q_alpha_psf_deg", "max_abs_alpha_deg", "max_abs_gimbal_deg")
    rows = {}
    for label, extra in (("gust", {}), ("no_gust", {"vehicle": {"gust_speed": 0.0}})):
        for name in ("wind", "wind-alpha-feedback"):
            progress(f"{name}{'' if not extra else ', no gust'} (in-process) ...")
            res = run(name, overrides=extra or None, backend="inprocess")
            s = summary_of(res)
            if not extra and name == "wind":
                flying = in_flight(res)
                k = int(np.argmax(np.where(flying, np.abs(res["vehicle.alpha"]), 0.0)))
                t_alpha, h_alpha = float(res.time[k]), float(res["vehicle.altitude"][k])
            rows[f"{label}_{'with' if name.endswith('feedback') else 'without'}_alpha_feedback"] = {
                **{k: s[k] for k in keys}, "drift_from_windless_ft_120s": float(trajectory_distance(res, nom)[-1])}
    better = {lab: {k: rows[f"{lab}_with_alpha_feedback"][k] < rows[f"{lab}_without_alpha_feedback"][k]
                    for k in (*keys, "drift_from_windless_ft_120s")} for lab in ("gust", "no_gust")}
    g, n = rows["gust_without_alpha_feedback"], rows["gust_with_alpha_feedback"]
    q, r = rows["no_gust_without_alpha_feedback"], rows["no_gust_with_alpha_feedback"]
    return check("wind_alpha_feedback_benefit", "The design wind (150 ft/s at 40,000 ft, from the west) with and "
                 "without angle-of-attack feedback K_alpha = 0.5 (3.16), with its 30 ft/s gust and without it: peak "
                 "Q-alpha, alpha and gimbal, and the drift from the windless trajectory at 120 s", "abstract, "
                 "section 3.3", "angle-of-attack feedback 'can significantly improve overall performance and "
                 "stability, especially in the presence of unexpected large wind disturbances'",
                 {**rows, "lower_with_feedback": better}, "psf*deg, deg, deg, ft", status="reported",
                 note=f"with the gust the feedback lowers the drift ({g['drift_from_windless_ft_120s']:,.0f} -> "
                      f"{n['drift_from_windless_ft_120s']:,.0f} ft) and the peak gimbal ({g['max_abs_gimbal_deg']:.2f} "
                      f"-> {n['max_abs_gimbal_deg']:.2f} deg) but raises the peak Q-alpha "
                      f"({g['max_q_alpha_psf_deg']:,.0f} -> {n['max_q_alpha_psf_deg']:,.0f} psf*deg): the gust's "
                      "peak rides on what the shear left. Without the gust the peak Q-alpha falls too "
                      f"({q['max_q_alpha_psf_deg']:,.0f} -> {r['max_q_alpha_psf_deg']:,.0f}). The peak |alpha| "
                      f"({g['max_abs_alpha_deg']:.2f} deg) is the same in all four runs: it comes at {t_alpha:.1f} s, "
                      f"{h_alpha:,.0f} ft up, before the feedback, faded in with the air speed, acts. A benefit in drift, gimbal and the shear's load, then, not in every measure the "
                      "claim's 'overall' covers (lower_with_feedback says which measure falls in each case)")


def nonlinear_checks(progress=print, out_dir: Path | None = None) -> list:
    from ...runs.outcomes import nominal_outcomes, trajectory_distance
    from ...runs.runner import run
    out = []
    progress("nominal ascent (in-process) ...")
    nom = run("nominal", backend="inprocess")
    o = nominal_outcomes(nom)
    out += vehicle_checks(nom)
    q0 = [float(nom[f"vehicle.q{k}"][0]) for k in (1, 2, 3, 4)]
    out.append(check("initial_quaternion", "Initial attitude quaternion on the pad", "section 2.2.7, Table 2.1",
                      [0.3594, -0.6089, -0.3625, 0.6072], q0, "-", 1e-4, rel=False))
    v0 = [float(nom[f"vehicle.v_eci_{a}"][0]) for a in "xyz"]
    out.append(check("initial_velocity_eci_ftps", "Initial ECI velocity (Earth rotation)", "Table 2.1",
                      [1340.65, -6.41, 0.0], v0, "ft/s", 0.01, rel=False))
    progress("Appendix C linearisation at 60 s of the rigid ascent ...")
    from aresi_cosim.analysis import linearize as lin
    op = operating_point(60.0, "rigid")
    t31 = lin.table31(op)
    ref31 = {"Iy_slugft2": 2.186e8, "m_slug": 38_901.0, "Tc_lbf": 2.361e6, "V_ftps": 1347.0,
             "C_N_alpha_per_rad": 0.1465 * 57.29578, "N_alpha_lbf_per_rad": 686_819.0, "M_alpha_per_s2": 0.3807,
             "M_delta_per_s2": 0.5726, "x_cg_ft": 53.19, "x_cp_ft": 121.2}
    got31 = {k: t31[k] for k in ref31}
    worst_k = max(ref31, key=lambda k: abs(got31[k] - ref31[k]) / abs(ref31[k]))
    worst = abs(got31[worst_k] - ref31[worst_k]) / abs(ref31[worst_k])
    out.append(check("table31_from_trajectory", "Table 3.1 at 60 s from our own rigid trajectory, through the "
                      "reduced pitch model C.30 of the Appendix C linearisation", "Table 3.1, eq C.30", ref31, got31,
                      "slug*ft^2, slug, lbf, ft/s, 1/rad, lbf/rad, 1/s^2, 1/s^2, ft, ft",
                      status="pass" if worst <= 0.03 else "fail",
                      note=f"largest relative difference {worst:.4f} ({worst_k}); tolerance 0.03, as the reference "
                           "trajectory is itself fitted (docs/reference_data.md). C_N_alpha: Table 3.1's 0.1465 is "
                           "per degree"))
    acc = lin.net_acceleration(op)
    ref_fd = 26.10
    err_g = abs(acc["minus_g_x_body"] - ref_fd) / ref_fd
    out.append(check("table31_net_acceleration", "Table 3.1's (F - D)/m at 60 s against the two quantities it can "
                      "be: -g_x, the body-x gravity that eq C.30a's coefficient is, and the thrust less drag over the "
                      "mass, from our own rigid trajectory", "Table 3.1, eq C.30a", ref_fd,
                      {"minus_g_x_body": acc["minus_g_x_body"], "thrust_minus_drag_over_m": acc["thrust_minus_drag_over_m"]},
                      "ft/s^2", status="pass" if err_g <= 0.03 else "fail",
                      note=f"-g_x = {acc['minus_g_x_body']:.2f} ft/s^2 is {100 * err_g:.1f} % from the table's 26.10 "
                           f"(tolerance 3 %, as table31_from_trajectory), where (T - D)/m = "
                           f"{acc['thrust_minus_drag_over_m']:.1f} ft/s^2 is more than twice it: the table's entry is "
                           "the gravity term of C.30a, not the net axial acceleration its label says (the pitch-plane "
                           "analyses keep the table's number, under its printed name)"))
    cmp = lin.compare(op)
    out.append(check("linearization_analytic_vs_numerical", "Appendix C analytic linearisation (C.18-C.29) against "
                      "central differences of the vehicle component, at 60 s", "Appendix C", "agree",
                      {"A_relative_frobenius": cmp["A_relative_frobenius"],
                       "B_relative_frobenius": cmp["B_relative_frobenius"],
                       "A_max_scaled_difference": cmp["A_max_scaled_difference"],
                       "A_worst_entry": list(cmp["A_worst_entry"])}, "-",
                      status="pass" if max(cmp["A_relative_frobenius"], cmp["B_relative_frobenius"]) < 1e-3 else "fail",
                      note="bound 1e-3 on the relative Frobenius norm of the difference; the largest single "
                           "difference is du/dt by u (drag against speed), which Appendix C leaves out"))
    out.append(_rigid_tf_from_vehicle(op, cmp))
    out.append(_flex_tf_from_vehicle(op, cmp))
    q_t31 = ref31["N_alpha_lbf_per_rad"] / (ref31["C_N_alpha_per_rad"] * _reference_area_ft2())
    out.append(check("nominal_max_qbar_psf", "Maximum dynamic pressure of the nominal ascent, beside the dynamic "
                      "pressure Table 3.1 fixes at 60 s", "section 1.3, Table 3.1", {"max": 800.0, "at_60_s": q_t31},
                      {"max": o["max_qbar_psf"], "at_s": o["t_max_qbar_s"], "at_60_s": o["qbar_60s_psf"]}, "psf, s",
                      status="reported",
                      note=f"{o['max_qbar_psf']:.0f} psf at {o['t_max_qbar_s']:.1f} s against the text's 'approximately "
                           f"800 psf'. Reported, not passed: the trajectory is fitted to Table 3.1, whose N_alpha / "
                           f"(S C_N_alpha) = {q_t31:.0f} psf at 60 s (ours {o['qbar_60s_psf']:.0f} psf), and the peak "
                           "follows from that fit a few seconds later; an 800 psf peak would need Q to fall 12 % "
                           "between the peak and 60 s (docs/reference_data.md)"))
    out.append(check("nominal_mach_120s", "Mach number at 120 s", "section 1.3", 4.5, o["mach_120s"], "-", 0.03))
    out.append(check("nominal_altitude_120s_ft", "Altitude at 120 s", "section 1.3", 130_000.0, o["altitude_120s_ft"],
                      "ft", 0.03))
    out.append(check("nominal_launch_azimuth_deg", "Launch azimuth for the 51.6 deg ISS orbit", "section 2.4, Fig 2.6",
                      42.0, o["launch_azimuth_deg"], "deg", 0.03, note="the reference says 'about 42 deg'"))
    out.append(check("nominal_roll_maneuver_deg", "Roll maneuver of the transition turn", "section 2.4, Fig 2.8",
                      48.0, o["roll_maneuver_deg"], "deg", 0.03, note="the reference says '48 deg'; 90 - azimuth"))
    out += _onset_checks(progress, out_dir)
    progress("roll drift with the modified command (in-process) ...")
    mc = run("roll-drift-modified-command", backend="inprocess")
    d = trajectory_distance(mc, nom)
    flown = _distance_flown(nom)
    identical = IDENTICAL_FRACTION * flown
    out.append(check("modified_command_max_deviation_ft", "Largest distance of the modified-command trajectory "
                      "(no roll control) from the nominal one (baseline law, with RCS)", "section 4.4, Figure 4.32",
                      f"identical (within {100 * IDENTICAL_FRACTION:g} % of the distance flown: {identical:.0f} ft)",
                      float(d.max()), "ft", status=claim(float(d.max()) <= identical),
                      note=f"{float(d.max()):.0f} ft at most ({float(d[np.searchsorted(nom.time, 60.0)]):.0f} ft at "
                           f"60 s), {100 * float(d.max()) / flown:.2f} % of the {flown:,.0f} ft flown from the pad: "
                           "the text says 'identical'; read as within a tenth of a percent of the distance flown (a "
                           "line's width on Figure 4.32), the trajectories are not. docs/decisions.md 29 accounts "
                           "for the difference: the nominal's 47 deg roll maneuver with the body-axis pitch integral, "
                           "and the 0.02 ft lateral cg offset of the reference data"))
    progress("the same law with the RCS working (in-process) ...")
    same = run("nominal", overrides={"controller": {"mode": 1}}, backend="inprocess")
    d1 = trajectory_distance(mc, same)
    out.append(check("modified_command_vs_rcs_ft", "Largest distance of the modified-command trajectory with the "
                      "RCS failed from the same law's with the RCS working", "section 4.4, Figure 4.32",
                      "identical", float(d1.max()), "ft", status="reported",
                      note=f"what the uncontrolled roll itself does to the trajectory: {float(d1.max()):.0f} ft at "
                           f"most, {100 * float(d1.max()) / _distance_flown(same):.3f} % of the distance flown from "
                           "the pad, against the text's 'identical'; the text compares with the nominal (modified_"
                           "command_max_deviation_ft), so this is reported"))
    progress("the rigid vehicle without filters beside the nominal (in-process) ...")
    out.append(_flex_vs_rigid(nom))
    out.append(_wind_alpha_feedback(progress, nom))
    out.append(_gamma4_flexible(progress))
    if out_dir is not None:
        _plot_fig432(Path(out_dir) / "fig432_trajectories.png",
                     {"nominal, baseline law, RCS": nom, "modified command, RCS failed": mc,
                      "modified command, RCS working": same}, float(nom["guidance.launch_azimuth"][-1]))
    return out


