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

G0 = 32.174  # ft/s^2, standard gravity for Isp
AE = 122.137  # ft^2, nozzle exit area (nomenclature)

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
LIFTOFF_MASS = 57_858.4  # slug
PROPELLANT_SLUG = 34_879.9  # slug
PITCH_OVER_DEG = 8.097  # guidance kick, copied into components/guidance/interface.py
BUCKET_START_S = 14.587  # fitted: where the thrust, falling from its early peak, reaches the bucket floor

# Shape of the 5-segment vacuum thrust, before 60 s (public-facts.md; no public 5-segment trace
# exists): the delivered thrust at sea level rises from LIFTOFF_SL_LBF at release to the public
# peak PEAK_SL_LBF at 5 s, holds it to 10 s, falls (a half cosine) to a bucket floor by
# BUCKET_START_S, holds the floor to 52 s and rises to Table 3.1's thrust at 60 s. The floor is
# not chosen: it is what makes the impulse to 60 s burn m0 - 38,901 slug at Isp_vac. After 60 s:
# the public 4-segment RSRM trace's second hump and tail-off, time-stretched from its 125 s burn
# to BURN_TIME and scaled to burn the rest of the propellant.
PEAK_SL_LBF = 3.6e6  # public-facts.md: about 3.6 Mlbf at or shortly after ignition (DM-1 static test)
LIFTOFF_SL_LBF = 3.3e6  # modelling choice: the rise to the peak over the first 5 s
# The early thrust is EARLY_SCALE times the public one: the largest for which Table 3.1 at 60 s and the
# 120 s envelope still hold (docs/reference_data.md, the trade-off: at the public peak the run reaches
# 60 s 2.5 % slow and 4.7 % high, Q = 630 psf where Table 3.1 has 704).
EARLY_SCALE = 0.875
P0_SL_PSF = 2116.22  # sea-level pressure: vacuum thrust = delivered + p0 A_e (eq 2.42)
_RSRM4_LATE_T = [70, 77, 80, 90, 100, 110, 112, 114, 116, 118, 120, 122, 124, 125]
_RSRM4_LATE_MLBF = [2.554, 2.583, 2.520, 2.213, 1.988, 1.682, 1.490, 1.082, 0.671, 0.430, 0.264, 0.137, 0.068, 0.0]
_STRETCH = BURN_TIME / 125.0
# Expected ambient pressure at 60 s on the nominal trajectory (psf); --check
# reports the pressure the run actually meets there.
P0_AT_60S = 531.0

MACH = [0.0, 0.5, 0.8, 0.9, 1.0, 1.1, 1.2, 1.37, 1.6, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0]
C_A = [0.50, 0.48, 0.52, 0.62, 0.85, 0.95, 0.92, 0.85, 0.78, 0.66, 0.56, 0.49, 0.41, 0.36, 0.33]
C_N_ALPHA = [6.9, 7.1, 7.5, 7.9, 8.6, 8.9, 8.8, 8.394, 8.0, 7.5, 7.0, 6.6, 6.1, 5.8, 5.6]
X_CP = [112.0, 112.0, 111.0, 110.0, 108.0, 112.0, 117.0, 121.6, 126.0, 131.0, 135.0, 138.0, 142.0, 145.0, 147.0]

BASE_ALT = [0.0, 20_000.0, 40_000.0, 60_000.0, 100_000.0, 150_000.0, 300_000.0]
BASE_FORCE = [0.0, 4_000.0, 9_000.0, 10_000.0, 8_000.0, 5_000.0, 0.0]


def thrust_table(m0=None, m_prop=None, bucket_start=None, early_scale=EARLY_SCALE):
    """(t, vacuum thrust, mass flow, bucket floor, late scale) of the shape above; early_scale scales
    the liftoff and peak thrust (the trade-off study of docs/reference_data.md)."""
    m0 = LIFTOFF_MASS if m0 is None else m0
    m_prop = PROPELLANT_SLUG if m_prop is None else m_prop
    tb = BUCKET_START_S if bucket_start is None else bucket_start
    if not 12.0 < tb < 52.0:
        raise ValueError(f"the bucket must start between 12 s and 52 s, got {tb}")
    c = ISP_VAC * G0  # lbf-s per slug
    peak, lift = early_scale * PEAK_SL_LBF + P0_SL_PSF * AE, early_scale * LIFTOFF_SL_LBF + P0_SL_PSF * AE
    t60 = T60_DELIVERED + P0_AT_60S * AE
    fall = np.linspace(0.0, 1.0, 7)[1:-1]
    t_early = np.array([0.0, 0.2, 5.0, 10.0, *(10.0 + fall * (tb - 10.0)), tb, 52.0, 60.0])
    w = np.array([0.0, 0.0, 0.0, 0.0, *(0.5 * (1.0 - np.cos(np.pi * fall))), 1.0, 1.0, 0.0])  # weight of the floor

    def early(floor):
        y = (1.0 - w) * np.array([lift, lift, peak, peak, *([peak] * len(fall)), peak, peak, t60]) + w * floor
        y[-1] = t60
        return y

    def impulse(ts, ys):
        return float(np.sum(0.5 * (ys[1:] + ys[:-1]) * np.diff(ts)))
    need_early = (m0 - M60) * c
    i0, i1 = impulse(t_early, early(0.0)), impulse(t_early, early(1.0))
    floor = (need_early - i0) / (i1 - i0)  # the impulse is linear in the floor
    t_late = np.array([60.0, *[x * _STRETCH for x in _RSRM4_LATE_T]])
    need_late = (m_prop - (m0 - M60)) * c
    j0 = impulse(t_late, np.array([t60, *([0.0] * len(_RSRM4_LATE_T))]))
    j1 = impulse(t_late, np.array([t60, *[v * 1e6 for v in _RSRM4_LATE_MLBF]]))
    s_late = (need_late - j0) / (j1 - j0)
    t = np.concatenate([t_early, t_late[1:]])
    y = np.concatenate([early(floor), s_late * np.array([v * 1e6 for v in _RSRM4_LATE_MLBF])])
    return t, y, y / c, floor, s_late


def mass_tables(consumed_60: float, consumed_total: float):
    c = [0.0, consumed_60, consumed_total]

    def lin(v0, v60):
        return [v0, v60, v60 + (v60 - v0) / consumed_60 * (consumed_total - consumed_60)]

    iyy = lin(2.8797e8, 2.186e8)
    ratio = [v / iyy[0] for v in iyy]
    return {
        "propellant_consumed_slug": c,
        "cg_x_ft": lin(220.31, 296.0 - 53.19),
        "cg_y_ft": [0.02] * 3,
        "cg_z_ft": [0.01] * 3,
        "Ixx": lin(1.2634e6, 9.2356e5),
        "Iyy": iyy,
        "Izz": lin(2.8798e8, 2.1860e8),
        "Ixy": [-1.5925e3 * r for r in ratio],
        "Ixz": [5.5250e4 * r for r in ratio],
        "Iyz": [-1.5263e3 * r for r in ratio],
    }


def fmt(xs, digits=7):
    return "[" + ", ".join(f"{v:.{digits}g}" for v in xs) + "]"


def render(m0: float = LIFTOFF_MASS, m_prop: float = PROPELLANT_SLUG,
           bucket_start: float = BUCKET_START_S, early_scale: float = EARLY_SCALE) -> tuple[str, str]:
    LIFTOFF = m0
    t, tvac, mdot, floor, s_late = thrust_table(m0, m_prop, bucket_start, early_scale)
    burn = np.concatenate([[0.0], np.cumsum(0.5 * (mdot[1:] + mdot[:-1]) * np.diff(t))])
    consumed_60 = float(np.interp(60.0, t, burn))
    consumed_total = float(burn[-1])
    mp = mass_tables(consumed_60, consumed_total)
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
        "gimbal_station_ft = 296.0",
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
        (f'provenance = "Fitted. Before 60 s: the delivered sea-level thrust rises from '
         f'{early_scale * LIFTOFF_SL_LBF / 1e6:g} Mlbf at release to a peak of {early_scale * PEAK_SL_LBF / 1e6:g} Mlbf '
         f'at 5 s ({early_scale:g} times the public {PEAK_SL_LBF / 1e6:g} Mlbf of public-facts.md: the most for which '
         f'Table 3.1 still holds, docs/reference_data.md), holds it to 10 s, falls to '
         f'a bucket floor of {floor / 1e6:.4f} Mlbf vacuum by {bucket_start:.2f} s (fitted), holds it to 52 s and rises '
         f'to T_vac(60 s) = 2.361e6 lbf (Table 3.1, delivered) + p0 A_e with p0 = {P0_AT_60S} psf; the floor makes '
         f'the motor burn {LIFTOFF - M60:.1f} slug by 60 s (liftoff mass minus the Table 3.1 mass) at Isp_vac = '
         f'{ISP_VAC} s (public-facts.md). After 60 s: the public 4-segment RSRM trace, stretched from 125 s to the '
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
         '53.19 ft, Table 3.1), Iyy 2.186e8 (Table 3.1), Izz 2.1860e8 and Ixx 9.2356e5 (Table 4.1). Burnout: linear '
         'extrapolation in propellant consumed (a modelling choice: the reference has no later point). Products of '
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
    info = (f"bucket floor {floor / 1e6:.4f} Mlbf vacuum from {bucket_start:.2f} s, late scale {s_late:.4f}; "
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


def _outcomes(x, early_scale=EARLY_SCALE):
    """The rigid ascent's outcomes with the data of x = (liftoff mass, propellant, pitch-over, bucket start)."""
    import tempfile

    from aresi_cosim.components.vehicle.reference_data import ReferenceData
    from aresi_cosim.orchestrator.aresi import nominal_outcomes, run_inprocess

    m0, mp, po, tb = x
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "ref.toml"
        path.write_text(render(m0, mp, tb, early_scale)[0])
        res = run_inprocess("rigid", data=ReferenceData(path), step=0.02,
                            overrides={"guidance": {"pitch_over": math.radians(po)}, "vehicle": {"max_substep": 0.02}})
    return nominal_outcomes(res)


def fit(early_scale=EARLY_SCALE, verbose=True):
    """Least-squares fit of (liftoff mass, propellant, pitch-over, bucket start) to TARGETS; the solution."""
    from scipy.optimize import least_squares

    def resid(x):
        out = _outcomes(x, early_scale)
        if verbose:
            print(f"  m0 {x[0]:9.1f}  m_prop {x[1]:9.1f}  pitch_over {x[2]:6.3f}  bucket {x[3]:6.3f} s ->",
                  "  ".join(f"{k} {out[k]:.5g}" for k in TARGETS), flush=True)
        return [(out[k] - v) / s for k, (v, s) in TARGETS.items()]

    x0 = [LIFTOFF_MASS, PROPELLANT_SLUG, PITCH_OVER_DEG, BUCKET_START_S]
    # bounded: the bucket must start between the peak's end (10 s) and the hold before 60 s (52 s)
    sol = least_squares(resid, x0, method="trf", bounds=([40_000.0, 20_000.0, 1.0, 12.5], [75_000.0, 50_000.0, 35.0, 51.5]),
                        x_scale=[500.0, 500.0, 0.5, 2.0], diff_step=[1e-3, 1e-3, 1e-2, 1e-3], max_nfev=80)
    if verbose:
        print("fit: liftoff mass %.1f slug, propellant %.1f slug, pitch-over %.4f deg, bucket from %.4f s"
              % tuple(sol.x))
    return sol.x


def trade_off(scales=(0.70, 0.75, 0.80, 0.85, 0.875, 0.90, 1.0)):
    """For each early thrust level (times the public liftoff and peak thrust), the best fit and what it
    meets: the table of docs/reference_data.md."""
    print("| early thrust (x public) | liftoff T/W | peak (Mlbf, sea level) | bucket from (s) | V(60 s) (ft/s) | "
          "h(60 s) (ft) | Q(60 s) (psf) | Mach (120 s) | h(120 s) (ft) | max Q (psf, s) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for k in scales:
        x = fit(k, verbose=False)
        o = _outcomes(x, k)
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
                    help="fit liftoff mass, propellant, pitch-over and the bucket's start to the targets")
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
