"""Tables 4.4 and 5.3: the axisymmetric body flown with the flight controller, each case's outcome."""

from __future__ import annotations

import math

import numpy as np

from .. import axisym as ax
from .common import check, claim

# tolerances on the steady oscillation M2 (Table 5.2): the run librates about M2, so its means are
# compared to M2's constants and its radius must never come near M1
M2_RADIUS_REL, M2_RATIO_REL, M2_Q1_ABS = 0.12, 0.02, 0.03


def table44_check(runs: dict) -> dict:
    got = {f"case{k}": ax.table44_outcome(r, ax.TABLE_4_4[k]) for k, r in runs.items()}
    ok = all(v["in_M_at_end"] for v in got.values()) and not got["case1"]["oscillates"] \
        and not got["case2"]["oscillates"] and got["case3"]["oscillates"] and got["case3"]["ends_in_stable_part"]
    return check("axisym_table44", "Table 4.4 cases on the axisymmetric body (p = 0, the original law): where each "
                 "ends and whether it oscillates", "Table 4.4, eqs 4.17-4.21, Figures 4.9-4.25",
                 {"case1": "converges to M", "case2": "converges to M",
                  "case3": f"oscillates (grows), then converges to M where q4 >= {ax.Q4E_CRITICAL:.4f}"}, got, "-",
                 status="pass" if ok else "fail",
                 note="M: q2 = q3 = q = r = 0 (4.20), within 2e-3 after 300 s; an oscillation: q2 changes sign 4 "
                      "times or more and grows past 5 times its start. Case 3 starts in the linearly unstable part "
                      f"of M (q1 = 0.85 > 0.7771) and ends at q1 = {got['case3']['q1_end']:.4f}, in the stable part "
                      "(Figure 4.11). Cases 1 and 2 ring down without growing")


def table53_check(runs: dict) -> dict:
    m2 = ax.m2()
    c1 = ax.table53_outcome(runs[1])
    c2 = ax.table53_outcome(runs[2])
    v = ax.lyapunov_5_17(runs[2])
    c2["lyapunov_never_increases"] = bool(np.all(np.diff(v) <= 1e-9))
    c2["lyapunov_end_over_start"] = float(v[-1] / v[0])
    ok1 = (abs(c1["radius_mean"] / m2["R"] - 1) <= M2_RADIUS_REL and c1["radius_min"] > 0.5 * m2["R"]
           and abs(c1["rate_ratio_mean"] / abs(m2["tau"]) - 1) <= M2_RATIO_REL
           and abs(c1["q1_mean"] - m2["c1"]) <= M2_Q1_ABS)
    ok2 = c2["end_residual"] < 1e-3 and c2["lyapunov_never_increases"]
    return check("axisym_table53", "Table 5.3 cases on the axisymmetric body (p = 0.005 rad/s): the original law "
                 "settles into the steady oscillation M2, the modified law 5.15 drives the axis home (M1)",
                 "Table 5.3, Table 5.2, eqs 5.13-5.21, Figures 5.10-5.24",
                 {"case1": {"R": m2["R"], "abs_tau": abs(m2["tau"]), "c1": m2["c1"]},
                  "case2": "converges to M1, V of 5.17 never increases"}, {"case1": c1, "case2": c2}, "-",
                 status="pass" if ok1 and ok2 else "fail",
                 note=f"case 1 over {c1['from_s']:g}-1500 s: |(q2, q3)| averages {c1['radius_mean']:.4f} (R = "
                      f"{m2['R']:.4f}, within {M2_RADIUS_REL:.0%}) and never falls below {c1['radius_min']:.4f}, "
                      f"|(q, r)| / |(q2, q3)| {c1['rate_ratio_mean']:.4f} (|tau| = {abs(m2['tau']):.4f}, within "
                      f"{M2_RATIO_REL:.0%}), q1 {c1['q1_mean']:.4f} (c1 = {m2['c1']:.4f}, within {M2_Q1_ABS}); case 2 "
                      f"ends {c2['end_residual']:.1e} from M1 after 1500 s, V falls to "
                      f"{c2['lyapunov_end_over_start']:.1e} of its start")


def spin_rates_check(runs: dict) -> dict:
    """Section 5.4's claim for the modified law 5.15: any spin rate, a changing one, any start."""
    from aresi_cosim.components.controller.baseline import BaselineController
    limit = BaselineController.interface.by_name["gimbal_limit"].start  # the limit the runs fly with
    got = {}
    for label, (mod, orig) in runs.items():
        t_from = min(200.0, float(mod["time"][-1]) / 2.0)  # the tail Table 5.3's outcome averages over
        got[label] = {**ax.table53_outcome(mod, t_from), **ax.lyapunov_outcome(mod, limit),
                      "p_end_rad_s": float(mod["p"][-1]),
                      "original_law_end_residual": ax.table53_outcome(orig, t_from)["end_residual"]}
    holds = all(v["end_residual"] < 1e-3 and v["never_increases_unsaturated"] for v in got.values())
    end = float(next(iter(runs.values()))[0]["time"][-1])
    saturated = [k for k, v in got.items() if not v["never_increases"]]
    stuck = [k for k, v in got.items() if v["original_law_end_residual"] >= 1e-3]
    return check("modified_law_spin_rates_5_4", "Section 5.4: the modified law 5.15 drives the symmetry axis home "
                 "(M1) at other spin rates, a spin rate a torque keeps changing, and a start far from the command",
                 "section 5.4, eqs 5.15-5.21", "converges to M1 at any p, constant or changing, from any start; "
                 "V of 5.17 never increases", got, "-, rad/s", status=claim(holds),
                 note=f"after {end:g} s the largest distance from M1 is "
                      f"{max(v['end_residual'] for v in got.values()):.1e} (bound 1e-3), and V never increases while "
                      f"the gimbal commands are inside their {math.degrees(limit):g} deg limit in "
                      f"{sum(v['never_increases_unsaturated'] for v in got.values())} of {len(got)} cases. "
                      + (f"V does rise while a command is clipped ({', '.join(saturated)}: largest rise per step "
                         f"{max(got[k]['largest_increase'] for k in saturated):.1e}): 5.19 is derived for the law "
                         "unclipped, and the run converges all the same. " if saturated else "")
                      + f"The original law from the same starts does not reach M1 in "
                        f"{len(stuck)} of {len(got)} cases ({', '.join(stuck) or 'none'}); its end residuals are in "
                        "original_law_end_residual")


def axisym_checks(progress=print, r44: dict | None = None, r53: dict | None = None) -> list:
    """The checks of the axisymmetric body; r44, r53: the runs of orchestrator.aresi.studies.axisym.
    table44_runs/table53_runs if made."""
    if r44 is None:
        progress("Table 4.4 on the axisymmetric body (3 runs of 300 s) ...")
        r44 = ax.table44_runs()
    if r53 is None:
        progress("Table 5.3 on the axisymmetric body (2 runs of 1500 s) ...")
        r53 = ax.table53_runs()
    progress("section 5.4's spin rates on the axisymmetric body (10 runs of 1500 s) ...")
    return [table44_check(r44), table53_check(r53), spin_rates_check(ax.spin_rate_runs())]
