"""Appendix B: the atmosphere, the aerodynamic tables and the rocket's properties of the reference data
(components/vehicle/data, docs/reference_data.md), not the dissertation's own curves, which its text
does not hold."""

from __future__ import annotations

import numpy as np

from aresi_cosim.components.vehicle.atmosphere import StandardAtmosphere
from aresi_cosim.components.vehicle.reference_data import ReferenceData

from ..studies.vehicle_facts import G0, RSRM4_VACUUM_TRACE
from .ascent import one
from .registry import figure

NOMINAL = "the nominal ascent (scenario nominal, in-process)"
# The appendix's curves are the dissertation's input data, which its text does not print: ours are
# drawn in their place, from tables made as docs/reference_data.md says.
OURS = ("our reference data in place of the dissertation's curve, whose numbers its text does not hold ({how}; "
        "docs/reference_data.md)")
DATA = "the reference data set (components/vehicle/data/ares_i_reference.toml)"
ATMOSPHERE = "the 1976 U.S. Standard Atmosphere table of the vehicle (components/vehicle/data/us1976_atmosphere.csv)"


def _line(fig, x, ys, xlabel, ylabel, markers=None):
    a = fig.add_subplot(1, 1, 1)
    for y, label in ys:
        a.plot(x, y, label=label)
    if markers is not None:
        for mx, my in markers:
            a.plot(mx, my, "o", ms=3, color="k")
    a.set_xlabel(xlabel)
    a.set_ylabel(ylabel)
    a.grid(True, alpha=0.3)
    if len(ys) > 1:
        a.legend(fontsize=8)
    return a


def _atmosphere(col: int):
    atm = StandardAtmosphere()
    h = np.linspace(0.0, 300_000.0, 601)
    return h, np.array([atm(x)[col] for x in h])


@figure("B.1", ATMOSPHERE)
def _b1(ctx, fig):
    h, a = _atmosphere(2)
    _line(fig, h / 1e3, [(a, "a")], "altitude (kft)", "speed of sound (ft/s)")


@figure("B.2", ATMOSPHERE)
def _b2(ctx, fig):
    h, rho = _atmosphere(0)
    ax = _line(fig, h / 1e3, [(rho, "rho")], "altitude (kft)", "density of air (slug/ft^3)")
    ax.set_yscale("log")


@figure("B.4", f"{DATA}: the base force table (an assumption; docs/reference_data.md)",
        stand_in=OURS.format(how="an assumption of at most 10,000 lbf"))
def _b4(ctx, fig):
    t = ReferenceData().table("base_force")
    _line(fig, np.array(t["altitude_ft"]) / 1e3, [(np.array(t["force_lbf"]) / 1e3, "base force")], "altitude (kft)",
          "base force (1000 lbf)", markers=zip(np.array(t["altitude_ft"]) / 1e3, np.array(t["force_lbf"]) / 1e3))


def _coefficient(fig, name: str, unit: str):
    t = ReferenceData().table("aerodynamics")
    m = np.array(t["mach"])
    y = np.array(t[name])
    _line(fig, m, [(y, name)], "Mach number (-)", f"{name} ({unit})", markers=zip(m, y))


@figure("B.5", f"{DATA}: C_A against Mach (the table's points, linear between them)",
        stand_in=OURS.format(how="a transonic peak shaped as public-facts.md guides"))
def _b5(ctx, fig):
    _coefficient(fig, "C_A", "-")


@figure("B.6", f"{DATA}: C_Y_beta against Mach", stand_in=OURS.format(how="-C_N_alpha, by axisymmetry"))
def _b6(ctx, fig):
    _coefficient(fig, "C_Y_beta", "1/rad")


@figure("B.7", f"{DATA}: C_N_alpha against Mach (Table 3.1's 0.1465 /deg at Mach 1.37)",
        stand_in=OURS.format(how="Table 3.1's value at Mach 1.37, a modelled shape elsewhere"))
def _b7(ctx, fig):
    _coefficient(fig, "C_N_alpha", "1/rad")


@figure("B.8", f"{DATA}: C_Mp_alpha against Mach (eq 2.62 from C_N_alpha and the cp station)",
        stand_in=OURS.format(how="eq 2.62 from our C_N_alpha and centre of pressure"))
def _b8(ctx, fig):
    _coefficient(fig, "C_Mp_alpha", "1/rad")


@figure("B.9", f"{DATA}: C_My_beta against Mach", stand_in=OURS.format(how="-C_Mp_alpha, by axisymmetry"))
def _b9(ctx, fig):
    _coefficient(fig, "C_My_beta", "1/rad")


@figure("B.3", "the design wind of scenario wind (components/vehicle/wind.py): the scalar speed against altitude, "
                "with its 1-cosine gust and without it", stand_in="the dissertation's wind profile is a caption only "
                "in its text (no curve, no numbers); the design wind we fly (public-facts.md, NASA-HDBK-1001 shape) "
                "is drawn in its place")
def _b3(ctx, fig):
    from dataclasses import replace

    from aresi_cosim.components.vehicle.interface import VEHICLE
    from aresi_cosim.components.vehicle.wind import WindProfile

    from ..system.scenarios import get_scenario
    given = {**{v.name: v.start for v in VEHICLE.parameters}, **get_scenario("wind").parameters.get("vehicle", {})}
    wind = WindProfile(given["wind_peak_speed"], given["wind_peak_altitude"], given["wind_shear_thickness"],
                       given["wind_decay_thickness"], given["wind_surface_speed"], given["wind_from_azimuth"],
                       given["gust_speed"], given["gust_center_altitude"], given["gust_thickness"])
    h = np.linspace(0.0, 100_000.0, 2001)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot([wind.speed(x) for x in h], h / 1000.0, label="with the gust")
    ax.plot([replace(wind, gust_speed=0.0).speed(x) for x in h], h / 1000.0, "--", label="without it")
    ax.set_xlabel(f"wind speed, from {np.degrees(wind.from_azimuth):.0f} deg azimuth (ft/s)")
    ax.set_ylabel("altitude (kft)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)


@figure("B.10", f"{NOMINAL}: vehicle.mass times g0 = {G0} ft/s^2",
        stand_in=OURS.format(how="liftoff mass and propellant fitted to Table 3.1 and section 1.3"))
def _b10(ctx, fig):
    r = ctx.nominal
    one(fig, r, [(r["vehicle.mass"] * G0 / 1e6, "weight")], "weight (Mlb)")


@figure("B.11", f"{NOMINAL}: vehicle.thrust (delivered, 2.42) and the vacuum thrust table of {DATA}, beside "
        "the public 4-segment RSRM trace (public-facts.md)",
        stand_in=OURS.format(how="a smooth curve of the public 4-segment trace's kind through Table 3.1's thrust, "
                                 "its levels fitted"))
def _b11(ctx, fig):
    r = ctx.nominal
    p = ReferenceData().table("propulsion")
    a = one(fig, r, [(r["vehicle.thrust"] / 1e6, "delivered thrust")], "thrust (Mlbf)")
    a.plot(p["time_s"], np.array(p["vacuum_thrust_lbf"]) / 1e6, "--", color="0.4", label="vacuum thrust (table)")
    a.plot(*RSRM4_VACUUM_TRACE, ":", color="0.55", label="4-segment RSRM, vacuum (public)")
    a.set_xlim(0, max(p["time_s"]))
    a.legend(fontsize=8)


@figure("B.12", f"{NOMINAL}: vehicle.Ixx, Iyy, Izz",
        stand_in=OURS.format(how="the dissertation's values at liftoff and at 60 s, then a mass build-up's change"))
def _b12(ctx, fig):
    r = ctx.nominal
    a = one(fig, r, [(r[f"vehicle.I{k}"], f"I{k}") for k in ("xx", "yy", "zz")], "moment of inertia (slug ft^2)")
    a.set_yscale("log")
