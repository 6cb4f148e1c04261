"""`aresi validate` writes every check id, with the statuses its checks earn."""

import json
import re
from pathlib import Path

import pytest

from aresi_cosim.orchestrator.cli import main

pytestmark = pytest.mark.slow  # aresi validate flies the reference ascents

REQUIRED = ["initial_quaternion", "initial_velocity_eci_ftps", "table31_from_trajectory", "rigid_tf_t60_poles",
            "rigid_tf_t60_zeros", "rigid_tf_t60_gain", "flex_tf_t60_poles", "flex_tf_t60_zeros", "flex_tf_t60_gain",
            "pd_no_filters_max_real_pole", "pd_nmp_max_real_pole", "margins_pd_nmp_t60", "mu_peak",
            "rolldrift_B_t60", "rolldrift_q4e_critical_t60", "rolldrift_onset_linear_s",
            "rolldrift_onset_nonlinear_s", "oscillation_m2", "nominal_max_qbar_psf", "nominal_mach_120s",
            "nominal_altitude_120s_ft", "nominal_launch_azimuth_deg", "nominal_roll_maneuver_deg",
            "modified_command_max_deviation_ft", "modified_command_vs_rcs_ft", "drift_minimum_steady_drift_ratio",
            "margins_flown_loop_t60", "mu_peak_flown_loop", "rigid_tf_from_vehicle_t60", "mu_exact_frequency_shifts",
            "vehicle_liftoff_thrust_to_weight", "vehicle_peak_thrust_lbf", "vehicle_burnout_mass_lb",
            "vehicle_public_mass_budget", "axisym_table44", "axisym_table53", "rolldrift_onset_profiles",
            "table31_net_acceleration", "mu_coarse_grid_peak", "weight_covers_samples_3_17",
            "wind_alpha_feedback_benefit", "appendix_c_flex_model_vs_341", "gamma4_flex_redesigned_filters",
            "flex_vs_rigid_nonlinear_3_5", "load_minimum_unstable_3_33", "lqr_gains_3_34", "modified_law_spin_rates_5_4",
            "vehicle_mass_buildup", "vehicle_total_impulse_lbf_s"]
# claims of the reference the model does not meet (each note says why)
NOT_REPRODUCED = {"margins_pd_nmp_t60", "mu_peak", "weight_covers_samples_3_17", "gamma4_flex_redesigned_filters",
                  "modified_command_max_deviation_ft"}
ROOT = Path(__file__).resolve().parents[2]
FIELDS = {"id", "kind", "description", "source", "reference", "value", "tolerance", "unit", "status", "note"}


def test_validate_writes_every_id(tmp_path, capsys):
    code = main(["validate", "--out", str(tmp_path), "--quiet"])
    last = capsys.readouterr().out.strip().splitlines()[-1]
    checks = json.loads((tmp_path / "validation.json").read_text())
    by_id = {c["id"]: c for c in checks}
    assert not set(REQUIRED) - set(by_id)
    for c in checks:
        assert set(c) == FIELDS
    must_pass = ["initial_quaternion", "initial_velocity_eci_ftps", "rigid_tf_t60_poles", "rigid_tf_t60_zeros",
                 "rigid_tf_t60_gain", "flex_tf_t60_gain", "pd_no_filters_max_real_pole", "pd_nmp_max_real_pole",
                 "rolldrift_B_t60", "rolldrift_q4e_critical_t60", "oscillation_m2", "nominal_mach_120s",
                 "nominal_altitude_120s_ft", "table31_from_trajectory", "rigid_tf_from_vehicle_t60", "axisym_table44",
                 "axisym_table53", "flex_vs_rigid_nonlinear_3_5", "load_minimum_unstable_3_33", "lqr_gains_3_34",
                 "modified_law_spin_rates_5_4"]
    for i in must_pass:
        assert by_id[i]["status"] == "pass", by_id[i]
    # the claims the model does not meet are counted on their own, and the last line names the count
    assert {c["id"] for c in checks if c["status"] == "not_reproduced"} == NOT_REPRODUCED
    n = {st: sum(c["status"] == st for c in checks) for st in ("pass", "fail", "not_reproduced", "reported")}
    assert last.startswith(f"{n['pass']} pass, 0 fail, {len(NOT_REPRODUCED)} not reproduced, {n['reported']} reported;")
    # the margins and mu: false on the reference's own tables, with both numbers in the note
    margins = by_id["margins_pd_nmp_t60"]
    assert -6.0 < margins["value"]["gain_margin_db"] < 0 and margins["value"]["phase_margin_deg"] < 30.0
    assert "own data" in margins["note"] and f"{margins['value']['gain_margin_db']:.2f} dB" in margins["note"]
    assert 1.0 < by_id["mu_peak"]["value"] < 1.05
    # the kinds as they are: the fit targets and what follows from them are calibration
    for i in ("rigid_tf_from_vehicle_t60", "appendix_c_flex_model_vs_341", "nominal_max_qbar_psf",
              "table31_net_acceleration"):
        assert by_id[i]["kind"] == "calibration", i
    for i in ("margins_flown_loop_t60", "rolldrift_gamma_bound", "rolldrift_q4e_critical_t60"):
        assert by_id[i]["kind"] == "consistency", i
    # max Q: reported beside the Q Table 3.1 fixes at 60 s, not passed
    qbar = by_id["nominal_max_qbar_psf"]
    assert qbar["status"] == "reported" and qbar["reference"]["at_60_s"] == pytest.approx(704, abs=1)
    assert qbar["value"]["at_60_s"] == pytest.approx(qbar["reference"]["at_60_s"], rel=0.01)
    assert qbar["value"]["at_60_s"] < qbar["value"]["max"] < qbar["reference"]["max"]
    # the modified command against 'identical': 0.1 % of the distance flown
    dev = by_id["modified_command_max_deviation_ft"]
    assert "identical" in dev["reference"] and dev["value"] > 500.0
    assert by_id["modified_command_vs_rcs_ft"]["status"] == "reported"
    assert by_id["modified_command_vs_rcs_ft"]["reference"] == "identical"
    # the claims checked now: flexible beside rigid, load minimum, LQR, the modified law's spin rates
    fvr = by_id["flex_vs_rigid_nonlinear_3_5"]["value"]
    assert fvr["loss_of_control_s"] == {"flexible": None, "rigid": None}
    assert max(max(f["peak_rel"]) for f in fvr["figures"].values()) < 0.2
    lm = by_id["load_minimum_unstable_3_33"]["value"]
    assert lm["stable_above"] == 0 and lm["grid_points_above"] > 1000 and lm["B0_vs_characteristic_polynomial_rel"] < 1e-9
    lqr = by_id["lqr_gains_3_34"]["value"]
    assert lqr["max_real_part_1_s"] < 0 and lqr["cost_lqr"] < lqr["cost_table41_pd"]
    assert lqr["steady_drift_ratio"] == pytest.approx(-1.0)
    spins = by_id["modified_law_spin_rates_5_4"]["value"]
    assert len(spins) == 5 and all(v["end_residual"] < 1e-3 and v["never_increases_unsaturated"] for v in spins.values())
    assert any(v["original_law_end_residual"] > 1e-2 for v in spins.values())
    # the mass build-up moves the cg forward where the dissertation's anchors move it aft
    build = by_id["vehicle_mass_buildup"]
    assert build["status"] == "reported" and build["value"]["cg_travel_to_60s_ft"]["buildup"] < 0
    assert build["value"]["cg_travel_to_60s_ft"]["data"] == pytest.approx(22.5, abs=0.01)
    assert all(v > 142.0 for v in build["value"]["upper_cg_needed_ft"].values())
    imp = by_id["vehicle_total_impulse_lbf_s"]
    assert imp["status"] == "reported" and 0.78 < imp["value"]["propellant_lb"] / imp["reference"]["propellant_lb"] < 0.84
    # M2: 5.13b's sign is the misprint; the invariant oscillation has Table 5.2's positive c4
    m2 = by_id["oscillation_m2"]["value"]
    assert m2["c4"] == pytest.approx(0.6268, abs=1e-4) and m2["c4_5_13b_as_printed"] == -m2["c4"]
    # ... and the plain grids a study might have used miss the narrow bending peak: below it, and below 0.8858
    coarse = by_id["mu_coarse_grid_peak"]
    assert coarse["status"] == "reported" and coarse["kind"] == "reference" and coarse["reference"] == 0.8858
    grids = [v for k, v in coarse["value"].items() if k.startswith("grid_")]
    assert len(grids) == 7 and max(grids) < 0.8858 < coarse["value"]["dense"] == by_id["mu_peak"]["value"]
    assert 0.05 < coarse["value"]["band_above_reference_rad_s"] < 0.25
    # Figure 3.17's weight does not cover the samples Table 3.4 gives: reported with where and by how much
    cover = by_id["weight_covers_samples_3_17"]
    assert cover["value"]["worst_ratio"] < 1.0 < 1.0 + cover["value"]["fraction_below"]
    assert cover["value"]["w_i_dc"] < cover["value"]["envelope_dc"]
    # the abstract's alpha feedback in a large wind: less drift in both cases, more Q-alpha with the gust
    wind = by_id["wind_alpha_feedback_benefit"]["value"]
    assert by_id["wind_alpha_feedback_benefit"]["status"] == "reported"
    for case in ("gust", "no_gust"):
        assert wind[f"{case}_with_alpha_feedback"]["drift_from_windless_ft_120s"] < \
            wind[f"{case}_without_alpha_feedback"]["drift_from_windless_ft_120s"]
    assert wind["lower_with_feedback"] == {
        "gust": {"max_q_alpha_psf_deg": False, "max_abs_alpha_deg": False, "max_abs_gimbal_deg": True,
                 "drift_from_windless_ft_120s": True},
        "no_gust": {"max_q_alpha_psf_deg": True, "max_abs_alpha_deg": False, "max_abs_gimbal_deg": True,
                    "drift_from_windless_ft_120s": True}}
    # Table 3.1's 26.10 ft/s^2 is the body-x gravity of C.30a, not the net axial acceleration
    net = by_id["table31_net_acceleration"]
    assert net["status"] == "pass" and net["value"]["minus_g_x_body"] == pytest.approx(26.10, rel=0.03)
    assert net["value"]["thrust_minus_drag_over_m"] > 2 * 26.10
    # 4 Kd on the flexible vehicle: the printed filters fail at once, the redesign holds at 60 s but not to 120 s
    g4 = by_id["gamma4_flex_redesigned_filters"]
    assert g4["note"].startswith("not reproduced")
    assert g4["value"]["loss_of_control_s"]["rigid"] is None and g4["value"]["loss_of_control_s"]["flexible_printed"] < 10
    assert 60.0 < g4["value"]["loss_of_control_s"]["flexible_redesigned"] < 120.0
    assert g4["value"]["linear_t60"]["redesigned"]["max_real_part_1_s"] < 0 < g4["value"]["linear_t60"]["printed_3_42_3_43"]["max_real_part_1_s"]
    # Appendix C's flexible model of our vehicle is eq 3.41 over the band the loop acts in
    flex = by_id["appendix_c_flex_model_vs_341"]
    assert flex["status"] == "pass" and flex["kind"] == "calibration"
    assert flex["value"]["band_0.1_40"]["magnitude_rel"] < 0.05 and flex["value"]["bending_pole_frequency_rel"] < 1e-3
    assert flex["value"]["gain"] == pytest.approx(-0.9036, rel=0.02)
    for i in ("drift_minimum_steady_drift_ratio", "bending_weights_3_51"):
        assert by_id[i]["status"] == "pass", by_id[i]
    # the loop as flown (with the pitch integral): stable, and its margins below the PD loop's, as the
    # integral's phase lag makes them
    flown, pd = by_id["margins_flown_loop_t60"]["value"], by_id["margins_flown_loop_t60"]["reference"]
    assert by_id["margins_flown_loop_t60"]["status"] == "pass" and flown["max_real_part_1_s"] < 0
    assert flown["phase_margin_deg"] < pd["phase_margin_deg"] and pd["gain_margin_db"] < flown["gain_margin_db"] < 0
    assert pd["slowest_real_part_1_s"] < flown["slowest_real_part_1_s"] < 0
    # exact +-10 % bending shifts are stable where 3.48 as written is not; mu of the flown loop is reported
    shifts = by_id["mu_exact_frequency_shifts"]
    assert shifts["status"] == "pass" and shifts["reference"]["as_written_worst_real_part_1_s"] > 0
    assert shifts["value"]["flown"]["exact_worst_real_part_1_s"] < 0
    assert by_id["mu_peak_flown_loop"]["status"] == "reported" and 0.9 < by_id["mu_peak_flown_loop"]["value"] < 1.1
    # our vehicle's own transfer function: the short-period pair and the gain as 3.35, the slow pair apart
    ours = by_id["rigid_tf_from_vehicle_t60"]["value"]["analytic"]
    assert ours["slow_pole"] == pytest.approx(0.0217, rel=0.02) and ours["zero"] == pytest.approx(-0.0366, rel=0.02)
    # the public figures: reported against ours, and the budget that rules the public masses out
    assert by_id["vehicle_peak_thrust_lbf"]["reference"] == 3.6e6 and by_id["vehicle_peak_thrust_lbf"]["status"] == "reported"
    budget = by_id["vehicle_public_mass_budget"]["value"]
    assert budget["ideal_gain_ftps"] - budget["speed_60s_ftps"] == pytest.approx(budget["losses_ftps"])
    assert budget["drag_factor_needed"] > 5 and budget["public_isp_needed_s"] < 0.9 * budget["isp_vacuum_s"]
    # the scenario's onset is reported (chosen profile); the family decides, on rows from real runs
    assert by_id["rolldrift_onset_nonlinear_s"]["status"] == "reported"
    rows = by_id["rolldrift_onset_profiles"]["value"]
    assert len(rows) >= 6 and all(r["verdict"] in ("holds", "fails", "open") for r in rows)
    # a criterion of our own whose disagreement the note explains: reported with both sides, never a fail
    assert by_id["rolldrift_onset_profiles"]["status"] == ("pass" if all(r["verdict"] != "fails" for r in rows)
                                                           else "reported")
    assert not [c["id"] for c in checks if c["status"] == "not_implemented"]
    # every check says what it is; the fit targets are not passed off as validation
    assert {c["kind"] for c in checks} == {"reference", "calibration", "consistency"}
    assert {c["id"] for c in checks if c["kind"] == "calibration"} >= {"table31_from_trajectory", "nominal_mach_120s",
                                                                     "nominal_altitude_120s_ft"}
    # a clean checkout validates: no check fails, and the command exits 0
    assert [c["id"] for c in checks if c["status"] == "fail"] == [] and code == 0
    # the numbers README.md and docs/analysis.md state of these checks are the ones measured here
    docs = (ROOT / "README.md").read_text() + (ROOT / "docs" / "analysis.md").read_text()
    flown = by_id["modified_command_max_deviation_ft"]
    assert f"{flown['value']:.0f} ft of the nominal trajectory" in docs
    gimbal = by_id["flex_vs_rigid_nonlinear_3_5"]["value"]["figures"]["2.23 gimbal angles delta_y, delta_z (deg)"]
    assert f"{gimbal['peak_flexible'][0]:.3f} deg against {gimbal['peak_rigid'][0]:.3f}" in docs
    assert f"K = ({lqr['K1_K2_K3'][0]:.4f}"[4:] in docs and f"{lqr['cost_lqr']:.1f} from unit initial states" in docs
    assert f"{lm['grid_points_above']:,} points" in docs and f"{lm['stable_below']} of {lm['grid_points_below']:,} points" in docs
    assert f"{by_id['mu_peak']['value']:.4f}" in docs
    g4v = by_id["gamma4_flex_redesigned_filters"]["value"]
    flat = " ".join(docs.split())
    assert f"loses control at {g4v['loss_of_control_s']['flexible_printed']:.1f} s" in flat
    assert (f"keeps control to {g4v['loss_of_control_s']['flexible_redesigned']:.1f} s (within "
            f"{g4v['distance_to_the_rigid_run_before_it_ft']:,.0f} ft of the rigid run") in flat
    t43 = by_id["table43_root_loci"]["value"]
    assert (f"(largest real part {t43['case1']:.3f} and {t43['case2']:.3f}) and case 3 is unstable "
            f"({t43['case3']:+.3f})") in flat and f"case 3 is stable ({t43['case3_gamma4']:.3f})" in flat
    gb = by_id["rolldrift_gamma_bound"]
    assert (f"at q4e = 0.766 is {gb['reference']:.5f}" in flat
            and f"the smallest stabilising gamma is {gb['value']['case3_aero']:.3f}" in flat)
    assert f"-g_x = {by_id['table31_net_acceleration']['value']['minus_g_x_body']:.2f} ft/s^2" in flat
    rows = {r["profile"]: r for r in by_id["rolldrift_onset_profiles"]["value"]}
    own = rows["torque -600 ft*lbf (the scenario's)"]
    assert f"It holds for the scenario's profile ({own['lag_s']:+.1f} s)" in flat
    assert f"-300 ft*lbf diverges at {rows['torque -300 ft*lbf']['t_nonlinear_s']:.1f} s without crossing" in flat
    assert f"-1 deg/s diverges {-rows['roll rate -1 deg/s, no torque']['lag_s']:.1f} s *before* the crossing" in flat
    assert (f"(-1200, -2400 ft*lbf) {rows['torque -1200 ft*lbf']['lag_s']:.1f} and "
            f"{rows['torque -2400 ft*lbf']['lag_s']:.1f} s after it") in flat
    spans = [r["roll_error_at_divergence_deg"] for r in rows.values() if r["roll_error_at_divergence_deg"]]
    assert f"The roll error at divergence spans {min(spans):.0f}-{max(spans):.0f} deg" in flat
    figs = by_id["flex_vs_rigid_nonlinear_3_5"]["value"]["figures"]
    others = [f for k, f in figs.items() if not k.startswith("2.23")]
    assert (f"keep their peaks within {100 * max(max(f['peak_rel']) for f in others):.1f} % and their RMS "
            f"difference within {100 * max(max(f['rms_difference_rel']) for f in others):.1f} %") in flat
    # the README's last-line counts and the share of the distance flown
    readme = " ".join((ROOT / "README.md").read_text().split())
    n_not = sum(c["status"] == "not_reproduced" for c in checks)
    assert f"fail, {n_not} not reproduced, N reported" in readme
    share = re.search(r"([\d.]+) % of the ([\d,]+) ft flown", flown["note"])
    assert f"({float(share[1]):.1f} % of the distance flown)" in readme
    md = (tmp_path / "validation.md").read_text()
    assert last.split(";")[0] + "." in md and "Not reproduced" in md
    assert "fig432_trajectories.png" in md and (tmp_path / "fig432_trajectories.png").stat().st_size > 10_000
    assert all(f"`{i}`" in md for i in REQUIRED)
