"""The numbers docs/reference_data.md states of the vehicle data are the ones the data and the
nominal rigid ascent give: a change of the data that leaves the page behind fails here."""

import math
from pathlib import Path

import numpy as np
import pytest

from aresi_cosim.components.guidance.interface import GUIDANCE
from aresi_cosim.components.vehicle.reference_data import ReferenceData
from aresi_cosim.orchestrator.aresi import nominal_outcomes, run_inprocess
from aresi_cosim.orchestrator.aresi.studies import mass_buildup as mb
from aresi_cosim.orchestrator.aresi.studies.vehicle_facts import G0, ours, velocity_budget

DOC = Path(__file__).resolve().parents[2] / "docs" / "reference_data.md"


@pytest.fixture(scope="module")
def rigid():
    return run_inprocess("rigid")


@pytest.fixture(scope="module")
def doc():
    return " ".join(DOC.read_text().split())


def test_the_fitted_values_and_the_fit_table(rigid, doc):
    d = ReferenceData()
    mp = d.table("mass_properties")
    m0, prop = float(mp["liftoff_mass_slug"]), float(mp["propellant_consumed_slug"][-1])
    o, f = ours(rigid), nominal_outcomes(rigid)
    pitch_over = math.degrees(GUIDANCE.by_name["pitch_over"].start)
    assert (f"liftoff mass {m0:,.0f} slug ({m0 * G0 / 1e6:.3f} Mlb), propellant {prop:,.0f} slug "
            f"({prop * G0 / 1e6:.3f} Mlb), the early thrust {o['early_scale']:.3f} times the public one, "
            f"pitch-over {pitch_over:.2f} deg") in doc
    assert f"| {f['altitude_60s_ft']:,.0f} ft (Q = {f['qbar_60s_psf']:.1f} psf) |" in doc
    assert f"| {f['mach_120s']:.3f} |" in doc and f"| {f['altitude_120s_ft']:,.0f} ft |" in doc
    assert f"| {f['max_qbar_psf']:.0f} psf at {f['t_max_qbar_s']:.1f} s (reported, not fitted) |" in doc


def test_the_public_figures_table(rigid, doc):
    o, imp = ours(rigid), mb.total_impulse()
    assert (f"| {o['liftoff_thrust_to_weight']:.2f} ({o['liftoff_thrust_lbf'] / 1e6:.3f} Mlbf over "
            f"{o['liftoff_weight_lb'] / 1e6:.3f} Mlb) |") in doc
    assert (f"| {o['peak_thrust_lbf'] / 1e6:.3f} Mlbf delivered at {o['t_peak_thrust_s']:.1f} s "
            f"({o['peak_vacuum_thrust_lbf'] / 1e6:.3f} Mlbf vacuum) |") in doc
    assert f"| {o['liftoff_weight_lb'] / 1e6:.3f} Mlb (fitted) |" in doc
    assert f"| {o['propellant_lb'] / 1e6:.3f} Mlb |" in doc and f"| {o['burnout_mass_lb'] / 1e6:.3f} Mlb |" in doc
    assert (f"| {imp['total_impulse_lbf_s'] / 1e6:.1f} million lbf*s ({100 * (1 - imp['ratio']):.0f} % less) |"
            in doc)
    assert o["cg_travel_ft"] < 0 and f"| {-o['cg_travel_ft']:.1f} ft forward:" in doc


def test_the_mass_buildup_paragraphs(doc):
    c = mb.compare()
    lo, t60, bo = c["liftoff"], c["t60"], c["burnout"]
    assert (f"puts the lift-off cg at {lo['buildup']['cg_ft']:.1f} ft aft of the top and moves it "
            f"{-c['cg_travel_to_60s_ft']['buildup']:.1f} ft forward by 60 s") in doc
    assert (f"the data's is {-100 * lo['Iyy_rel']:.0f} % and {-100 * t60['Iyy_rel']:.0f} % under the build-up's "
            "at lift-off and 60 s") in doc
    moved = t60["data"]["cg_ft"] - bo["data"]["cg_ft"]
    assert (f"({moved:.1f} ft forward to burnout, {t60['data']['cg_ft']:.2f} -> {bo['data']['cg_ft']:.1f} ft, the "
            f"gimbal arm {t60['data']['gimbal_to_cg_ft']:.2f} -> {bo['data']['gimbal_to_cg_ft']:.1f} ft)") in doc
    assert f"(Iyy {t60['data']['Iyy']:.3e} -> {bo['data']['Iyy']:.3e} slug*ft^2)".replace("e+0", "e") in doc


def test_the_velocity_budget_paragraph(rigid, doc):
    b = velocity_budget(rigid)
    assert (f"Our run gains {b['ideal_gain_ftps']:,.0f} ft/s ideally and loses {b['losses_ftps']:,.0f} ft/s to "
            f"gravity, back-pressure, drag and steering on the way; of this, drag is {b['drag_loss_ftps']:.0f} ft/s") in doc
    assert f"an ideal gain of {b['public_ideal_gain_ftps']:,.0f} ft/s" in doc
    assert (f"it would need {b['public_needed_losses_ftps']:,.0f} ft/s of losses, {b['extra_losses_ftps']:.0f} ft/s "
            "more") in doc
    assert f"drag: {b['drag_factor_needed']:.0f} times ours" in doc and f"an Isp of {b['public_isp_needed_s']:.0f} s" in doc


def test_the_thrust_shape_paragraph(rigid, doc):
    d = ReferenceData()
    p = d.table("propulsion")
    t, y = np.array(p["time_s"]), np.array(p["vacuum_thrust_lbf"]) / 1e6
    o = ours(rigid)
    late = (t > 70.0) & (t < 90.0)
    assert (f"The fit (above) sets the early scale with the three other free parameters: {o['early_scale']:.3f}, so "
            f"a peak of {o['peak_thrust_lbf'] / 1e6:.2f} Mlbf delivered at {o['t_peak_thrust_s']:.0f} s "
            f"({100 * (1 - o['peak_thrust_lbf'] / 3.6e6):.0f} % under the public figure) and a liftoff "
            f"thrust-to-weight of {o['liftoff_thrust_to_weight']:.2f}") in doc
    assert (f"through {np.interp(20.0, t, y):.2f} Mlbf vacuum at 20 s and regresses slowly to "
            f"{np.interp(60.0, t, y):.2f} Mlbf at 60 s and {np.interp(64.0, t, y):.2f} Mlbf at 64 s; the second "
            f"hump reaches {y[late].max():.2f} Mlbf at {t[late][np.argmax(y[late])]:.1f} s") in doc
