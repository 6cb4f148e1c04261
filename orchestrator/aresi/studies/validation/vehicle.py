"""The reference vehicle data against the public figures (public-facts.md), and the velocity budget
that shows why they cannot all hold with Table 3.1."""

from __future__ import annotations

from .. import mass_buildup as mb
from ..vehicle_facts import PUBLIC, public_derived, velocity_budget
from ..vehicle_facts import ours as our_values
from .common import check


def vehicle_checks(nom) -> list:
    """nom: the nominal ascent's Results (in-process)."""
    o, d, b = our_values(nom), public_derived(), velocity_budget(nom)
    build, imp = mb.compare(), mb.total_impulse()
    lo, t60, bo = build["liftoff"], build["t60"], build["burnout"]
    why = ("Table 3.1 wins (public-facts.md): with its 60 s mass and speed the velocity budget fixes the liftoff "
           "mass (vehicle_public_mass_budget)")
    return [
        check("vehicle_liftoff_thrust_to_weight", "Thrust-to-weight at liftoff (delivered thrust at the pad over "
              "the liftoff weight)", "public-facts.md (first stage, stack masses)", d["liftoff_thrust_to_weight"],
              o["liftoff_thrust_to_weight"], "-", status="reported",
              note=f"public: {PUBLIC['peak_thrust_lbf'][0] / 1e6:.1f} Mlbf over {PUBLIC['gross_liftoff_weight_lb'][0] / 1e6:.1f} "
                   f"Mlb [D]; ours {o['liftoff_thrust_lbf'] / 1e6:.3f} Mlbf over {o['liftoff_weight_lb'] / 1e6:.3f} Mlb. "
                   f"The early thrust ({o['early_scale']:.3f} times the public) is fitted: the most for which Table "
                   "3.1's state at 60 s holds with an early hump as long as the public trace's; a higher one needs "
                   "a shorter hump, down to a spike (docs/reference_data.md shows the trade-off)"),
        check("vehicle_peak_thrust_lbf", "Peak delivered thrust of the first stage", "public-facts.md (first stage)",
              PUBLIC["peak_thrust_lbf"][0], o["peak_thrust_lbf"], "lbf", status="reported",
              note=f"ours at {o['t_peak_thrust_s']:.1f} s ({o['peak_vacuum_thrust_lbf'] / 1e6:.3f} Mlbf in vacuum), "
                   f"{100 * (o['peak_thrust_lbf'] / PUBLIC['peak_thrust_lbf'][0] - 1):+.0f} %. With the public peak "
                   "the run reaches 60 s too slow and too high, even with the early thrust a 1 s spike: the faster "
                   "early climb leaves the dense air sooner, and no bucket after it brings Table 3.1's state back "
                   "(docs/reference_data.md, the trade-off)"),
        check("vehicle_burnout_mass_lb", "Mass at first-stage burnout", "public-facts.md (first stage, stack masses)",
              d["burnout_mass_lb"], o["burnout_mass_lb"], "lb", status="reported",
              note=f"public: {PUBLIC['gross_liftoff_weight_lb'][0] / 1e6:.1f} Mlb gross less "
                   f"{PUBLIC['propellant_lb'][0] / 1e6:.3f} Mlb of propellant [D]; ours {o['liftoff_weight_lb'] / 1e6:.3f} "
                   f"Mlb less {o['propellant_lb'] / 1e6:.3f} Mlb, burnout at {o['burn_time_s']:g} s (public "
                   f"{PUBLIC['burn_time_s'][0]:g} s). The cg is {abs(o['cg_travel_ft']):.1f} ft "
                   f"{'aft' if o['cg_travel_ft'] > 0 else 'forward'} of its lift-off station at burnout: the "
                   "dissertation's two points (liftoff, 60 s), then the mass build-up's change "
                   "(vehicle_mass_buildup). " + why),
        check("vehicle_mass_buildup", "The reference data's cg and pitch inertia against a mass build-up of the "
              "stack from the public figures (upper part, motor case, a grain burning radially) at lift-off, 60 s "
              "and burnout", "nomenclature, Table 3.1, public-facts.md",
              {k: build[k]["buildup"] for k in ("liftoff", "t60", "burnout")},
              {**{k: build[k]["data"] for k in ("liftoff", "t60", "burnout")},
               "upper_cg_needed_ft": {k: build[k]["upper_cg_needed_ft"] for k in ("liftoff", "t60", "burnout")},
               "cg_travel_to_60s_ft": build["cg_travel_to_60s_ft"]}, "slug, ft, slug*ft^2",
              status="reported",
              note=f"the build-up ({mb.BASIS}) puts the lift-off cg at {lo['buildup']['cg_ft']:.1f} ft and moves it "
                   f"{-build['cg_travel_to_60s_ft']['buildup']:.1f} ft forward by 60 s, as burning the motor's "
                   f"propellant leaves the mass forward of it; the dissertation's cg is {lo['data']['cg_ft']:.2f} ft "
                   f"at lift-off and moves {build['cg_travel_to_60s_ft']['data']:.1f} ft aft by 60 s (gimbal to cg "
                   f"{lo['data']['gimbal_to_cg_ft']:.1f} -> {t60['data']['gimbal_to_cg_ft']:.2f} ft, Table 3.1). For the "
                   f"stack's cg to sit there the upper part's cg would have to be at {lo['upper_cg_needed_ft']:.0f} ft "
                   f"at lift-off and {t60['upper_cg_needed_ft']:.0f} ft at 60 s, inside the motor's span "
                   f"({build['motor_span_ft'][0]:g}-{build['motor_span_ft'][1]:g} ft): no stack with its upper stage "
                   "forward of the motor meets both anchors. The pitch inertia agrees better: the data's is "
                   f"{100 * lo['Iyy_rel']:+.0f} % from the build-up's at lift-off, {100 * t60['Iyy_rel']:+.0f} % at 60 s "
                   f"and {100 * bo['Iyy_rel']:+.0f} % at burnout. The data keep the dissertation's anchors (every "
                   "chapter 3-5 analysis rests on Table 3.1's 53.19 ft arm); after 60 s the cg moves as the "
                   "build-up's does and the inertia scales as the build-up's, so the data's cg stays "
                   f"{bo['cg_difference_ft']:.0f} ft aft of the build-up's to burnout (gimbal to cg "
                   f"{bo['data']['gimbal_to_cg_ft']:.1f} ft there)"),
        check("vehicle_total_impulse_lbf_s", "Total vacuum impulse and propellant of the first-stage motor",
              "public-facts.md (first stage)", {"total_impulse_lbf_s": imp["public_total_impulse_lbf_s"],
                                                "propellant_lb": imp["public_propellant_lb"]},
              {"total_impulse_lbf_s": imp["total_impulse_lbf_s"], "propellant_lb": imp["propellant_lb"],
               "burn_time_s": imp["burn_time_s"]}, "lbf*s, lb, s", status="reported",
              note=f"ours {imp['total_impulse_lbf_s'] / 1e6:.1f} million lbf*s from {imp['propellant_lb'] / 1e6:.3f} "
                   f"Mlb at Isp {imp['isp_vacuum_s']:g} s, {100 * (imp['ratio'] - 1):+.0f} % from the public "
                   f"{PUBLIC['propellant_lb'][0] / 1e6:.3f} Mlb motor's {imp['public_total_impulse_lbf_s'] / 1e6:.1f} "
                   f"million, over the public {PUBLIC['burn_time_s'][0]:g} s: a four-segment motor's load burned "
                   "over the five-segment time. The dissertation's envelope forces it: Table 3.1's mass at 60 s and "
                   "Mach 4.5 at 130,000 ft at 120 s fix the liftoff mass and the propellant "
                   "(vehicle_public_mass_budget)"),
        check("vehicle_public_mass_budget", "Velocity budget from liftoff to 60 s: the ideal gain Isp g0 ln(m0/m60), "
              "the speed of Table 3.1 and the losses between them, with our liftoff mass and the public one",
              "Table 3.1, public-facts.md", {"public_m0_slug": b["public_m0_slug"],
                                             "losses_needed_ftps": b["public_needed_losses_ftps"],
                                             "isp_needed_s": b["public_isp_needed_s"]}, b, "ft/s, slug, s",
              status="reported",
              note=f"our run loses {b['losses_ftps']:.0f} ft/s to 60 s (drag {b['drag_loss_ftps']:.0f} ft/s of it). The "
                   f"public 2.0 Mlb would need {b['public_needed_losses_ftps']:.0f} ft/s of losses "
                   f"(+{b['extra_losses_ftps']:.0f} ft/s: {b['drag_factor_needed']:.0f} times our drag loss) or an Isp "
                   f"of {b['public_isp_needed_s']:.0f} s instead of {b['isp_vacuum_s']:.0f} s on the same trajectory; "
                   "so no data set meets Table 3.1, the mission profile and the public masses together"),
    ]
