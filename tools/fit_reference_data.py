"""Write components/vehicle/data/ares_i_reference.toml: the reference vehicle data set.

The dissertation publishes the vehicle's aerodynamic, thrust, mass and inertia
histories only as figures. This script builds the tables from (a) the
dissertation's numbers (eq 2.59, Table 2.1, Table 3.1, Table 4.1, the
nomenclature), (b) public facts (docs/public-facts.md), and
(c) a few shape parameters chosen so that the nominal closed-loop ascent meets
the dissertation's published outcomes. Every table in the output says which.
`python tools/fit_reference_data.py --check` runs the nominal ascent and prints
the outcomes against their targets (the same numbers the tests assert).

Usage: python tools/fit_reference_data.py [--check | --fit | --trade-off]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "components" / "vehicle" / "data" / "ares_i_reference.toml"
sys.path.insert(0, str(ROOT))

from aresi_cosim.orchestrator.aresi.studies.vehicle_facts import RSRM4_VACUUM_TRACE  # noqa: E402

G0 = 32.174  # ft/s^2, standard gravity for Isp
AE = 122.137  # ft^2, nozzle exit area (nomenclature)
GIMBAL_STATION_FT = 296.0  # X_g (nomenclature)

# ---------------------------------------------------------------- anchors
M60 = 38_901.0  # slug, Table 3.1
T60_DELIVERED = 2.361e6  # lbf, Table 3.1
ISP_VAC = 268.0  # s, public-facts.md [P]
BURN_TIME = 126.0  # s, public-facts.md [P]


# ----------------------------------------------------------- fit choices
# Liftoff mass and propellant load: fitted (--fit) so that the nominal ascent meets
# Table 3.1 at 60 s (V = 1347 ft/s, and Q = 704 psf, i.e. N_alpha / (S CN_alpha))
# and the 120 s envelope (Mach 4.5 at 130,000 ft). The public 2.0 Mlb liftoff and
# 1.385 Mlb propellant (public-facts.md) cannot meet them at Isp 268 s: with those,
# V(60 s) is 1,949 ft/s and Mach(120 s) 6.6. The dissertation wins (public-facts.md).
LIFTOFF_MASS = 57_896.9  # slug
PROPELLANT_SLUG = 34_952.1  # slug
PITCH_OVER_DEG = 7.7065  # guidance kick, copied into components/guidance/interface.py
# The early hump lasts as the public 4-segment trace's does, to 20 s (public-facts.md); the early thrust
# is then fitted: a higher one needs a shorter hump, down to a 1 s spike (--trade-off, docs/reference_data.md).
SHOULDER_S = 20.0

# Shape of the 5-segment vacuum thrust (public-facts.md: no public 5-segment trace exists; the
# 4-segment trace's kind, "high early peak, a bucket near max Q, a second hump, tail-off"). One
# shape-preserving C1 curve (PCHIP: no overshoot between knots) through a few knots, tabulated every
# TABLE_STEP_S:
#   release to 0.2 s  the liftoff thrust (a modelling choice: 3.3 Mlbf public-scaled, rising to the peak)
#   6 s               the peak, EARLY_SCALE (fitted) times the public 3.6 Mlbf "at or shortly after
#                     ignition"
#   SHOULDER_S        the end of the early hump (in a star-grained motor, where the star's points
#                     burn out): 35 % of the way from the bucket level back to the peak (the 35 %
#                     is a shape choice)
#   35 s              the bucket level: not chosen, it makes the impulse to 60 s burn m0 - 38,901 slug
#   52 s, 60 s        into Table 3.1's thrust at 60 s (30 % of the way from it to the bucket level at 52 s)
#   64 s              the bucket's lowest point, 1.5 % under T(60), near max Q
#   77.6 s on         the public 4-segment RSRM trace from its second hump (77 s) through the tail-off,
#                     stretched from its 125 s to BURN_TIME and scaled to burn the rest of the propellant
# The thrust therefore has no flat floor, no kink and no minimum at a table's time.
PEAK_SL_LBF = 3.6e6  # public-facts.md: about 3.6 Mlbf at or shortly after ignition (DM-1 static test)
LIFTOFF_SL_LBF = 3.3e6  # modelling choice: the thrust at release, below the peak it rises to
PEAK_S = 6.0
BUCKET_KNOT_S, INTO_T60_KNOT_S, BUCKET_LOW_S = 35.0, 52.0, 64.0
SHOULDER_FRACTION, INTO_T60_FRACTION, BUCKET_LOW_FRACTION = 0.35, 0.3, 0.985
TABLE_STEP_S = 0.5
EARLY_SCALE = 0.8102  # fitted, with the liftoff mass, the propellant and the pitch-over
P0_SL_PSF = 2116.22  # sea-level pressure: vacuum thrust = delivered + p0 A_e (eq 2.42)
_LATE_FROM = RSRM4_VACUUM_TRACE[0].index(77)  # the 4-segment trace from its second hump
_RSRM4_LATE_T = RSRM4_VACUUM_TRACE[0][_LATE_FROM:]
_RSRM4_LATE_MLBF = RSRM4_VACUUM_TRACE[1][_LATE_FROM:]
_STRETCH = BURN_TIME / 125.0
# Expected ambient pressure at 60 s on the nominal trajectory (psf); --check
# reports the pressure the run actually meets there.
P0_AT_60S = 531.0

# After 60 s the cg and inertia follow a mass build-up of the stack (orchestrator/aresi/studies/
# mass_buildup.py) from the dissertation's 60 s point: the anchors hold, and the change after them is
# the build-up's (docs/reference_data.md). Points after 60 s, evenly in propellant consumed:
LATE_MASS_POINTS = 6

MACH = [0.0, 0.5, 0.8, 0.9, 1.0, 1.1, 1.2, 1.37, 1.6, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0]
C_A = [0.50, 0.48, 0.52, 0.62, 0.85, 0.95, 0.92, 0.85, 0.78, 0.66, 0.56, 0.49, 0.41, 0.36, 0.33]
C_N_ALPHA = [6.9, 7.1, 7.5, 7.9, 8.6, 8.9, 8.8, 8.394, 8.0, 7.5, 7.0, 6.6, 6.1, 5.8, 5.6]
X_CP = [112.0, 112.0, 111.0, 110.0, 108.0, 112.0, 117.0, 121.6, 126.0, 131.0, 135.0, 138.0, 142.0, 145.0, 147.0]

BASE_ALT = [0.0, 20_000.0, 40_000.0, 60_000.0, 100_000.0, 150_000.0, 300_000.0]
BASE_FORCE = [0.0, 4_000.0, 9_000.0, 10_000.0, 8_000.0, 5_000.0, 0.0]


def _curve(bucket, s_late, shoulder, early_scale):
    from scipy.interpolate import PchipInterpolator

    peak = early_scale * PEAK_SL_LBF + P0_SL_PSF * AE
    lift = early_scale * LIFTOFF_SL_LBF + P0_SL_PSF * AE
    t60 = T60_DELIVERED + P0_AT_60S * AE
    kt = [0.0, 0.2, PEAK_S, shoulder, BUCKET_KNOT_S, INTO_T60_KNOT_S, 60.0, BUCKET_LOW_S,
          *[x * _STRETCH for x in _RSRM4_LATE_T]]
    kv = [lift, lift, peak, bucket + SHOULDER_FRACTION * (peak - bucket), bucket,
          t60 + INTO_T60_FRACTION * (bucket - t60), t60, BUCKET_LOW_FRACTION * t60,
          *[v * 1e6 * s_late for v in _RSRM4_LATE_MLBF]]
    return PchipInterpolator(kt, kv)


def thrust_table(m0=None, m_prop=None, shoulder=None, early_scale=EARLY_SCALE):
    """(t, vacuum thrust, mass flow, bucket level, late scale) of the shape above; early_scale scales
    the liftoff and peak thrust (the trade-off of docs/reference_data.md)."""
    from scipy.optimize import brentq

    m0 = LIFTOFF_MASS if m0 is None else m0
    m_prop = PROPELLANT_SLUG if m_prop is None else m_prop
    tb = SHOULDER_S if shoulder is None else shoulder
    if not PEAK_S + 1.0 <= tb <= BUCKET_KNOT_S - 5.0:
        raise ValueError(f"the shoulder must lie between {PEAK_S + 1:g} s and {BUCKET_KNOT_S - 5:g} s, got {tb}")
    c = ISP_VAC * G0  # lbf-s per slug
    t = np.arange(0.0, BURN_TIME + TABLE_STEP_S / 2, TABLE_STEP_S)
    early = t <= 60.0 + 1e-9
    # the table, not the curve, is what the vehicle integrates: the impulses are the table's (trapezoids)
    bucket = brentq(lambda f: np.trapezoid(_curve(f, 1.0, tb, early_scale)(t[early]), t[early]) - (m0 - M60) * c,
                    0.5e6, 5.0e6)
    s_late = brentq(lambda s: np.trapezoid(_curve(bucket, s, tb, early_scale)(t), t) - m_prop * c, 0.2, 5.0)
    y = _curve(bucket, s_late, tb, early_scale)(t)
    y[-1] = 0.0
    return t, y, y / c, bucket, s_late


def mass_tables(m0: float, m_prop: float, consumed_60: float, consumed_total: float):
    """The two anchors; after 60 s, the build-up's change added to (cg) or multiplied into (inertia) them."""
    from aresi_cosim.orchestrator.aresi.studies.mass_buildup import stack_of

    late = list(np.linspace(consumed_60, consumed_total, LATE_MASS_POINTS + 1)[1:])
    c = [0.0, consumed_60, *late]
    b60 = stack_of(consumed_60, m0, m_prop, GIMBAL_STATION_FT)
    built = [stack_of(x, m0, m_prop, GIMBAL_STATION_FT) for x in late]

    def follow(v0, v60, key, relative):
        if relative:
            return [v0, v60, *[v60 * b[key] / b60[key] for b in built]]
        return [v0, v60, *[v60 + b[key] - b60[key] for b in built]]

    iyy = follow(2.8797e8, 2.186e8, "Iyy", True)
    ratio = [v / iyy[0] for v in iyy]
    return {
        "propellant_consumed_slug": c,
        "cg_x_ft": follow(220.31, GIMBAL_STATION_FT - 53.19, "cg_ft", False),
        "cg_y_ft": [0.02] * len(c),
        "cg_z_ft": [0.01] * len(c),
        "Ixx": follow(1.2634e6, 9.2356e5, "Ixx", True),
        "Iyy": iyy,
        "Izz": follow(2.8798e8, 2.1860e8, "Iyy", True),  # axisymmetric build-up: Izz changes as Iyy
        "Ixy": [-1.5925e3 * r for r in ratio],
        "Ixz": [5.5250e4 * r for r in ratio],
        "Iyz": [-1.5263e3 * r for r in ratio],
    }


def fmt(xs, digits=7):
    return "[" + ", ".join(f"{v:.{digits}g}" for v in xs) + "]"


def render(m0: float = LIFTOFF_MASS, m_prop: float = PROPELLANT_SLUG,
           shoulder: float = SHOULDER_S, early_scale: float = EARLY_SCALE) -> tuple[str, str]:
    LIFTOFF = m0
    t, tvac, mdot, bucket, s_late = thrust_table(m0, m_prop, shoulder, early_scale)
    burn = np.concatenate([[0.0], np.cumsum(0.5 * (mdot[1:] + mdot[:-1]) * np.diff(t))])
    consumed_60 = float(np.interp(60.0, t, burn))
    consumed_total = float(burn[-1])
    mp = mass_tables(m0, m_prop, consumed_60, consumed_total)
    b = 12.16
    xa = 275.6
    cmpa = [cn * (xa - xcp) / b for cn, xcp in zip(C_N_ALPHA, X_CP)]
    lines = [
        "# Ares-I reference vehicle data set. Generated by tools/fit_reference_data.py: edit that script,",
        "# not this file. Units: ft, slug, lbf, s, rad; stations are distances aft of the vehicle top",
        "# (structural frame S of eq 2.9). Each section's `provenance` says where its numbers come from.",
        "",
        "[geometry]",
        'provenance = "Dissertation nomenclature: S, b, A_e, X_a, X_g (magnitudes; stations aft of the top)."',
        "reference_area_ft2 = 116.2",
        "reference_length_ft = 12.16",
        "aero_reference_station_ft = 275.6",
        f"gimbal_station_ft = {GIMBAL_STATION_FT}",
        "nozzle_exit_area_ft2 = 122.137",
        "",
        "[initial_state]",
        'provenance = "Position: Table 2.1 as printed. Euler angles: section 2.2.7. V(0) = omega_e x r(0) (eq 2.5) '
        'and omega_B(0) = C^{B/I} omega_e are computed, not stored. Pad longitude: section 2.2.1 (geographic, '
        'for the Greenwich angle of the Earth-fixed frame)."',
        "position_eci_ft = [-8.7899e4, -1.8385e7, 9.9605e6]",
        "euler_123_deg = [89.9881, -28.6090, -90.2739]",
        "pad_longitude_deg = -80.6208",
        "",
        "[propulsion]",
        (f'provenance = "A smooth (shape-preserving cubic, PCHIP) curve through a few knots of vacuum thrust, tabulated '
         f'every {TABLE_STEP_S:g} s; the shape is the 4-segment RSRM trace\'s kind (public-facts.md: early peak, a '
         f'bucket near max Q, a second hump, tail-off). The delivered sea-level thrust is '
         f'{early_scale * LIFTOFF_SL_LBF / 1e6:.4g} Mlbf at release (a modelling choice) and peaks at '
         f'{early_scale * PEAK_SL_LBF / 1e6:.4g} Mlbf at {PEAK_S:g} s ({early_scale:.4g} times the public '
         f'{PEAK_SL_LBF / 1e6:g} Mlbf: fitted, the most for which Table 3.1 holds with the early hump as long as '
         f'the public trace\'s, docs/reference_data.md). The vacuum thrust then declines to a shoulder at '
         f'{shoulder:g} s (where the public trace\'s early hump ends) and regresses slowly through a bucket level '
         f'of {bucket / 1e6:.4f} Mlbf at {BUCKET_KNOT_S:g} s (not chosen: it makes the motor burn '
         f'{LIFTOFF - M60:.1f} slug by 60 s, the liftoff mass less the Table 3.1 mass, at Isp_vac = {ISP_VAC} s, '
         f'public-facts.md) to T_vac(60 s) = 2.361e6 lbf (Table 3.1, delivered) + p0 A_e with p0 = {P0_AT_60S} psf, '
         f'and to its lowest point, {100 * (1 - BUCKET_LOW_FRACTION):g} % lower, at {BUCKET_LOW_S:g} s near max Q. '
         f'From 77.6 s: the public 4-segment trace from its second hump (77 s) through the tail-off, stretched from 125 s to the '
         f'{BURN_TIME} s 5-segment burn and scaled by {s_late:.4f} to burn {m_prop:.1f} slug in all (fitted, see '
         f'[mass_properties]). Vacuum thrust = delivered + p0 A_e (eq 2.42). mass_flow = T_vac / (Isp g0)."'),
        f"isp_vacuum_s = {ISP_VAC}",
        f"time_s = {fmt(t)}",
        f"vacuum_thrust_lbf = {fmt(tvac)}",
        f"mass_flow_slug_s = {fmt(mdot)}",
        "",
        "[mass_properties]",
        ('provenance = "Tables against propellant consumed. Liftoff: cg (220.31, 0.02, 0.01) ft (nomenclature) and the '
         'inertia tensor of eq 2.59. At the propellant consumed by 60 s: cg 242.81 ft aft of the top (gimbal-to-cg '
         '53.19 ft, Table 3.1), Iyy 2.186e8 (Table 3.1), Izz 2.1860e8 and Ixx 9.2356e5 (Table 4.1). Between them: '
         'linear in propellant consumed. After 60 s: the change of a mass build-up of the stack from the public '
         'figures (orchestrator/aresi/studies/mass_buildup.py: the cg moves as the build-up\'s does, the inertia '
         'scales as the build-up\'s), from the 60 s point (a modelling choice: the reference has no later point; '
         'docs/reference_data.md). Products of '
         f'inertia scaled with Iyy. Liftoff mass {LIFTOFF:.1f} slug and propellant {m_prop:.1f} slug: fitted so that the '
         'nominal ascent meets Table 3.1 at 60 s and Mach 4.5 at 130,000 ft at 120 s (tools/fit_reference_data.py '
         '--check prints the outcomes). The public 2.0 Mlb liftoff and 1.385 Mlb propellant (public-facts.md) '
         'overshoot both at Isp 268 s; the dissertation wins."'),
        f"liftoff_mass_slug = {LIFTOFF:.1f}",
    ]
    for k, v in mp.items():
        lines.append(f"{k} = {fmt(v)}")
    lines += [
        "",
        "[aerodynamics]",
        ('provenance = "Fitted shapes; no public Ares-I tables exist (public-facts.md). C_N_alpha = 0.1465 /deg '
         '(8.394 /rad) at Mach 1.37 and the cp 121.6 ft aft of the top (121.2 ft ahead of the 60 s cg) are Table 3.1; '
         'elsewhere the slope peaks near Mach 1.1 and falls supersonically, and C_A rises through the transonic '
         'region to a peak near Mach 1.1 (public-facts.md shape guidance), its level set so that the nominal ascent '
         'meets V = 1347 ft/s at 60 s and Mach 4.5 at 120 s. C_Mp_alpha = C_N_alpha (X_a - X_cp) / b (eq 2.62). '
         'Axisymmetry: C_Y_beta = -C_N_alpha, C_My_beta = -C_Mp_alpha; C_N0 = C_Mp0 = C_Mr_beta = 0. Per rad."'),
        f"mach = {fmt(MACH)}",
        f"C_A = {fmt(C_A)}",
        f"C_N_alpha = {fmt(C_N_ALPHA)}",
        f"C_Y_beta = {fmt([-v for v in C_N_ALPHA])}",
        f"C_N0 = {fmt([0.0] * len(MACH))}",
        f"C_Mr_beta = {fmt([0.0] * len(MACH))}",
        f"C_Mp0 = {fmt([0.0] * len(MACH))}",
        f"C_Mp_alpha = {fmt(cmpa)}",
        f"C_My_beta = {fmt([-v for v in cmpa])}",
        f"x_cp_station_ft = {fmt(X_CP)}",
        "",
        "[base_force]",
        ('provenance = "Assumption (Figure B.4 is not in the text): a small base force that grows with altitude as '
         'the plume expands and vanishes in vacuum; at most 10,000 lbf, under 0.5 % of thrust."'),
        f"altitude_ft = {fmt(BASE_ALT)}",
        f"force_lbf = {fmt(BASE_FORCE)}",
        "",
    ]
    info = (f"bucket level {bucket / 1e6:.4f} Mlbf vacuum, shoulder at {shoulder:.2f} s, late scale {s_late:.4f}; "
            f"propellant {consumed_total:.1f} slug, consumed by 60 s {consumed_60:.1f} slug")
    return "\n".join(lines), info


def write():
    text, info = render()
    OUT.write_text(text)
    print(f"wrote {OUT}: {info}")


TARGETS = {  # outcome: (target, scale for the fit residual)
    "v_rel_60s_ftps": (1347.0, 13.0),
    "altitude_60s_ft": (33_700.0, 340.0),  # Q = 704 psf at V = 1347 ft/s
    "mach_120s": (4.5, 0.045),
    "altitude_120s_ft": (130_000.0, 1300.0),
}


def _outcomes(m0, mp, po, shoulder, early_scale):
    """The rigid ascent's outcomes with the data of this liftoff mass, propellant, pitch-over (deg),
    shoulder time and early scale."""
    import tempfile

    from aresi_cosim.components.vehicle.reference_data import ReferenceData
    from aresi_cosim.orchestrator.aresi import nominal_outcomes, run_inprocess

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "ref.toml"
        path.write_text(render(m0, mp, shoulder, early_scale)[0])
        res = run_inprocess("rigid", data=ReferenceData(path), step=0.02,
                            overrides={"guidance": {"pitch_over": math.radians(po)}, "vehicle": {"max_substep": 0.02}})
    return nominal_outcomes(res)


def fit(early_scale=None, verbose=True):
    """Least-squares fit to TARGETS of the liftoff mass, the propellant, the pitch-over and, with the
    shoulder at SHOULDER_S, the early scale; or, given an early scale, the shoulder's time (the
    trade-off). The four values, the last the early scale or the shoulder's time."""
    from scipy.optimize import least_squares

    def split(x):
        return (x[3], early_scale) if early_scale is not None else (SHOULDER_S, x[3])

    def resid(x):
        out = _outcomes(x[0], x[1], x[2], *split(x))
        if verbose:
            print(f"  m0 {x[0]:9.1f}  m_prop {x[1]:9.1f}  pitch_over {x[2]:6.3f}  {last} {x[3]:6.4f} ->",
                  "  ".join(f"{k} {out[k]:.5g}" for k in TARGETS), flush=True)
        return [(out[k] - v) / s for k, (v, s) in TARGETS.items()]

    if early_scale is None:  # the early scale between half and all of the public thrust
        last, x3, lo, hi, xs = "early scale", EARLY_SCALE, 0.5, 1.0, 0.02
    else:  # the shoulder between 1 s after the peak and 5 s before the bucket's knot
        last, x3, lo, hi, xs = "shoulder (s)", SHOULDER_S, PEAK_S + 1.0, BUCKET_KNOT_S - 5.0, 2.0
    x0 = [LIFTOFF_MASS, PROPELLANT_SLUG, PITCH_OVER_DEG, min(max(x3, lo), hi)]
    sol = least_squares(resid, x0, method="trf", bounds=([40_000.0, 20_000.0, 1.0, lo], [75_000.0, 50_000.0, 35.0, hi]),
                        x_scale=[500.0, 500.0, 0.5, xs], diff_step=[1e-3, 1e-3, 1e-2, 1e-3], max_nfev=80)
    if verbose:
        print(f"fit: liftoff mass {sol.x[0]:.1f} slug, propellant {sol.x[1]:.1f} slug, pitch-over {sol.x[2]:.4f} deg, "
              f"{last} {sol.x[3]:.4f}")
    return sol.x


def trade_off(scales=(0.75, 0.80, 0.85, 0.875, 0.90, 0.95, 1.0)):
    """For each early thrust level (times the public liftoff and peak thrust), the best fit with the
    shoulder free and what it meets: the table of docs/reference_data.md."""
    print("| early thrust (x public) | liftoff T/W | peak (Mlbf, sea level) | hump ends (s) | V(60 s) (ft/s) | "
          "h(60 s) (ft) | Q(60 s) (psf) | Mach (120 s) | h(120 s) (ft) | max Q (psf, s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for k in scales:
        x = fit(k, verbose=False)
        o = _outcomes(*x, k)
        tw = k * LIFTOFF_SL_LBF / (x[0] * G0)
        print(f"| {k:g} | {tw:.2f} | {k * PEAK_SL_LBF / 1e6:.2f} | {x[3]:.1f} | {o['v_rel_60s_ftps']:.1f} | "
              f"{o['altitude_60s_ft']:,.0f} | {o['qbar_60s_psf']:.0f} | {o['mach_120s']:.3f} | "
              f"{o['altitude_120s_ft']:,.0f} | {o['max_qbar_psf']:.0f} at {o['t_max_qbar_s']:.1f} |", flush=True)


def check():
    from aresi_cosim.orchestrator.aresi import nominal_outcomes, run_inprocess
    res = run_inprocess("rigid")
    for k, v in nominal_outcomes(res).items():
        print(f"{k:32s} {v}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="run the nominal ascent and print its outcomes")
    ap.add_argument("--fit", action="store_true",
                    help="fit liftoff mass, propellant, pitch-over and the early thrust to the targets")
    ap.add_argument("--trade-off", action="store_true",
                    help="fit at each early thrust level and print what each meets (a few minutes)")
    a = ap.parse_args()
    if a.fit:
        fit()
        sys.exit(0)
    if a.trade_off:
        trade_off()
        sys.exit(0)
    write()
    if a.check:
        check()
