"""The reference vehicle data against the public figures (public-facts.md), and the velocity budget
that shows why they cannot all hold with Table 3.1."""

from __future__ import annotations

from ..vehicle_facts import PUBLIC, public_derived, velocity_budget
from ..vehicle_facts import ours as our_values
from .common import check


def vehicle_checks(nom) -> list:
    """nom: the nominal ascent's Results (in-process)."""
    o, d, b = our_values(nom), public_derived(), velocity_budget(nom)
    why = ("Table 3.1 wins (public-facts.md): with its 60 s mass and speed the velocity budget fixes the liftoff "
           "mass (vehicle_public_mass_budget)")
    return [
        check("vehicle_liftoff_thrust_to_weight", "Thrust-to-weight at liftoff (delivered thrust at the pad over "
              "the liftoff weight)", "public-facts.md (first stage, stack masses)", d["liftoff_thrust_to_weight"],
              o["liftoff_thrust_to_weight"], "-", status="reported",
              note=f"public: {PUBLIC['peak_thrust_lbf'][0] / 1e6:.1f} Mlbf over {PUBLIC['gross_liftoff_weight_lb'][0] / 1e6:.1f} "
                   f"Mlb [D]; ours {o['liftoff_thrust_lbf'] / 1e6:.3f} Mlbf over {o['liftoff_weight_lb'] / 1e6:.3f} Mlb, "
                   "inside the 1.5-1.9 of a five-segment first stage. The early thrust is the most for which Table "
                   "3.1's state at 60 s still holds (0.875 times the public peak); docs/reference_data.md shows the "
                   "trade-off"),
        check("vehicle_peak_thrust_lbf", "Peak delivered thrust of the first stage", "public-facts.md (first stage)",
              PUBLIC["peak_thrust_lbf"][0], o["peak_thrust_lbf"], "lbf", status="reported",
              note=f"ours at {o['t_peak_thrust_s']:.1f} s ({o['peak_vacuum_thrust_lbf'] / 1e6:.3f} Mlbf in vacuum), "
                   f"{100 * (o['peak_thrust_lbf'] / PUBLIC['peak_thrust_lbf'][0] - 1):+.0f} %. With the public peak "
                   "the run reaches 60 s 2.5 % slow and 4.7 % high (Q 630 psf against Table 3.1's 704): the faster "
                   "early climb leaves the dense air sooner, and no bucket after it brings the 60 s state back "
                   "(docs/reference_data.md)"),
        check("vehicle_burnout_mass_lb", "Mass at first-stage burnout", "public-facts.md (first stage, stack masses)",
              d["burnout_mass_lb"], o["burnout_mass_lb"], "lb", status="reported",
              note=f"public: {PUBLIC['gross_liftoff_weight_lb'][0] / 1e6:.1f} Mlb gross less "
                   f"{PUBLIC['propellant_lb'][0] / 1e6:.3f} Mlb of propellant [D]; ours {o['liftoff_weight_lb'] / 1e6:.3f} "
                   f"Mlb less {o['propellant_lb'] / 1e6:.3f} Mlb, burnout at {o['burn_time_s']:g} s (public "
                   f"{PUBLIC['burn_time_s'][0]:g} s). The cg moves {o['cg_travel_ft']:.1f} ft aft by burnout, "
                   "extrapolated past the dissertation's two points (liftoff, 60 s). " + why),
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
