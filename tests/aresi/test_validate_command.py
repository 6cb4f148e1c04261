"""`aresi validate` writes every check id, with the statuses its checks earn."""

import json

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
            "wind_alpha_feedback_benefit", "appendix_c_flex_model_vs_341", "gamma4_flex_redesigned_filters"]
FIELDS = {"id", "kind", "description", "source", "reference", "value", "tolerance", "unit", "status", "note"}


def test_validate_writes_every_id(tmp_path):
    code = main(["validate", "--out", str(tmp_path), "--quiet"])
    checks = json.loads((tmp_path / "validation.json").read_text())
    by_id = {c["id"]: c for c in checks}
    assert not set(REQUIRED) - set(by_id)
    for c in checks:
        assert set(c) == FIELDS
    must_pass = ["initial_quaternion", "initial_velocity_eci_ftps", "rigid_tf_t60_poles", "rigid_tf_t60_zeros",
                 "rigid_tf_t60_gain", "flex_tf_t60_gain", "pd_no_filters_max_real_pole", "pd_nmp_max_real_pole",
                 "rolldrift_B_t60", "rolldrift_q4e_critical_t60", "oscillation_m2", "nominal_mach_120s",
                 "nominal_altitude_120s_ft", "table31_from_trajectory", "rigid_tf_from_vehicle_t60", "axisym_table44",
                 "axisym_table53"]
    for i in must_pass:
        assert by_id[i]["status"] == "pass", by_id[i]
    # the reference's 0.8858 is not reproduced by its stated data (DESIGN.md): reported, with both bounds
    assert by_id["mu_peak"]["status"] == "reported" and 1.0 < by_id["mu_peak"]["value"] < 1.05
    # ... and the plain grids a study might have used miss the narrow bending peak: below it, and below 0.8858
    coarse = by_id["mu_coarse_grid_peak"]
    assert coarse["status"] == "reported" and coarse["kind"] == "reference" and coarse["reference"] == 0.8858
    grids = [v for k, v in coarse["value"].items() if k.startswith("grid_")]
    assert len(grids) == 7 and max(grids) < 0.8858 < coarse["value"]["dense"] == by_id["mu_peak"]["value"]
    assert 0.05 < coarse["value"]["band_above_reference_rad_s"] < 0.25
    # Figure 3.17's weight does not cover the samples Table 3.4 gives: reported with where and by how much
    cover = by_id["weight_covers_samples_3_17"]
    assert cover["status"] == "reported" and cover["value"]["worst_ratio"] < 1.0 < 1.0 + cover["value"]["fraction_below"]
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
    assert g4["status"] == "reported" and g4["note"].startswith("not reproduced")
    assert g4["value"]["loss_of_control_s"]["rigid"] is None and g4["value"]["loss_of_control_s"]["flexible_printed"] < 10
    assert 60.0 < g4["value"]["loss_of_control_s"]["flexible_redesigned"] < 120.0
    assert g4["value"]["linear_t60"]["redesigned"]["max_real_part_1_s"] < 0 < g4["value"]["linear_t60"]["printed_3_42_3_43"]["max_real_part_1_s"]
    # Appendix C's flexible model of our vehicle is eq 3.41 over the band the loop acts in
    flex = by_id["appendix_c_flex_model_vs_341"]
    assert flex["status"] == "pass" and flex["kind"] == "reference"
    assert flex["value"]["band_0.1_40"]["magnitude_rel"] < 0.05 and flex["value"]["bending_pole_frequency_rel"] < 1e-3
    assert flex["value"]["gain"] == pytest.approx(-0.9036, rel=0.02)
    for i in ("drift_minimum_steady_drift_ratio", "bending_weights_3_51", "modified_command_vs_rcs_ft"):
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
    md = (tmp_path / "validation.md").read_text()
    assert "fig432_trajectories.png" in md and (tmp_path / "fig432_trajectories.png").stat().st_size > 10_000
    assert all(f"`{i}`" in md for i in REQUIRED)
