"""What every check is: an id, what it compares, the reference and our value, and a status."""

from __future__ import annotations

import numpy as np


# What each check is, so that a reader can tell a validation from a fit: "reference" compares with a
# number or a claim the reference material states (the dissertation, or the public facts where it shows
# only figures) that the model was not fitted to; "calibration" with a number the reference data were
# fitted to reproduce, or that follows from one (docs/reference_data.md), so agreement shows the fit
# holds, not that the model is right; "consistency" compares two computations of our own (an analysis
# against the simulation, a linearisation against finite differences, a formula against the bisection
# it stands for, the table the inputs were typed from).
KINDS = {
    "reference": (
        "nominal_launch_azimuth_deg", "nominal_roll_maneuver_deg", "initial_velocity_eci_ftps",
        "rigid_tf_t60_poles", "rigid_tf_t60_zeros", "rigid_tf_t60_gain",
        "flex_tf_t60_poles", "flex_tf_t60_zeros", "flex_tf_t60_gain", "pd_no_filters_max_real_pole",
        "pd_nmp_max_real_pole", "margins_pd_nmp_t60", "bending_weights_3_51", "mu_peak",
        "drift_minimum_steady_drift_ratio", "rolldrift_B_t60", "table43_root_loci",
        "oscillation_m2", "axisym_table44", "axisym_table53",
        "modified_command_max_deviation_ft", "modified_command_vs_rcs_ft", "vehicle_liftoff_thrust_to_weight",
        "vehicle_peak_thrust_lbf", "vehicle_burnout_mass_lb", "vehicle_total_impulse_lbf_s", "mu_coarse_grid_peak",
        "weight_covers_samples_3_17", "wind_alpha_feedback_benefit", "gamma4_flex_redesigned_filters",
        "flex_vs_rigid_nonlinear_3_5", "load_minimum_unstable_3_33", "lqr_gains_3_34", "modified_law_spin_rates_5_4"),
    "calibration": ("table31_from_trajectory", "nominal_mach_120s", "nominal_altitude_120s_ft",
                    "rolldrift_onset_linear_s", "rigid_tf_from_vehicle_t60", "appendix_c_flex_model_vs_341",
                    "nominal_max_qbar_psf", "table31_net_acceleration"),
    "consistency": ("initial_quaternion", "linearization_analytic_vs_numerical", "rolldrift_onset_nonlinear_s",
                    "rolldrift_onset_profiles", "vehicle_public_mass_budget", "mu_peak_flown_loop",
                    "mu_exact_frequency_shifts", "margins_flown_loop_t60", "rolldrift_gamma_bound", "vehicle_mass_buildup",
                    "rolldrift_q4e_critical_t60"),
}
KIND_OF = {id_: kind for kind, ids in KINDS.items() for id_ in ids}
# in the order a reader must see them: a fault of the software, a claim of the reference the model does
# not meet, a number given beside the reference's with no claim to hold it to, agreement, a gap
STATUSES = ("fail", "not_reproduced", "reported", "pass", "not_implemented")


def claim(holds: bool) -> str:
    """The status of a claim of the reference the model is held to: "pass" where it meets it, and
    "not_reproduced" where, flown or analysed, it does not (the claim stays in the count on its own)."""
    return "pass" if holds else "not_reproduced"


def check(id, description, source, reference, value, unit, tol=None, rel=True, status=None, note=""):
    if id not in KIND_OF:
        raise KeyError(f"validation check {id!r} has no kind in validation/common.py KINDS")
    if status is None:
        ref = np.atleast_1d(np.asarray(reference, dtype=float))
        val = np.atleast_1d(np.asarray(value, dtype=float))
        err = np.abs(val - ref) / (np.abs(ref) if rel else 1.0)
        status = "pass" if val.shape == ref.shape and np.all(err <= tol) else "fail"
    if status not in STATUSES:
        raise ValueError(f"validation check {id!r}: status {status!r} is not one of {', '.join(STATUSES)}")
    return {"id": id, "kind": KIND_OF[id], "description": description, "source": source, "reference": reference,
            "value": value, "tolerance": None if tol is None else (f"relative {tol:g}" if rel else f"absolute {tol:g}"),
            "unit": unit, "status": status, "note": note}



def matched(found, expected):
    """The found roots nearest each expected one, in the expected order."""
    found = list(found)
    out = []
    for e in expected:
        k = int(np.argmin([abs(f - e) for f in found]))
        out.append(found.pop(k))
    return out


def zpk(tf):
    num = np.trim_zeros(np.asarray(tf.num[0][0], dtype=float), "f")
    den = np.asarray(tf.den[0][0], dtype=float)
    return np.roots(num), np.roots(den), num[0] / den[0]


def cplx(xs):
    return [float(x.real) if abs(x.imag) < 1e-12 else [float(x.real), float(x.imag)] for x in xs]


def short(x) -> str:
    """A check's reference or value in one line: floats to 6 digits, dicts as key: value (without the
    bulky "all"), lists in brackets."""
    if x is None:
        return ""
    if isinstance(x, float):
        return f"{x:.6g}"
    if isinstance(x, dict):
        return ", ".join(f"{k}: {short(v)}" for k, v in x.items() if k != "all")
    if isinstance(x, list):
        return "[" + ", ".join("{" + short(v) + "}" if isinstance(v, dict) else short(v) for v in x) + "]"
    return str(x)
