"""The mass build-up of the stack: its mass is the data's, its cg and pitch inertia those of the three
bodies computed here slice by slice, and it shows the data's cg anchors out of its reach."""

from __future__ import annotations

import numpy as np
import pytest

from aresi_cosim.components.vehicle.reference_data import ReferenceData
from aresi_cosim.orchestrator.aresi.studies import mass_buildup as mb

DATA = ReferenceData()
MP = DATA.table("mass_properties")
M0, PROP = MP["liftoff_mass_slug"], MP["propellant_consumed_slug"][-1]
X_G = DATA.geometry.gimbal_station_ft


def _sliced(consumed: float, n: int = 20_000) -> tuple[float, float, float]:
    """Mass, cg and Iyy of the three bodies cut into thin slices along x: each slice a disc or ring of
    its body's radial inertia about its own centre, moved to the stack's cg."""
    fwd = X_G - mb.MOTOR_LENGTH_FT
    inert = mb.BOOSTER_INERT_LB / 32.174
    upper = M0 - PROP - inert
    grain = PROP - consumed
    bore2 = mb.GRAIN_OUTER_RADIUS_FT ** 2 - grain / mb.GRAIN_DENSITY_SLUG_FT3 / mb.MOTOR_LENGTH_FT / np.pi
    bodies = [(upper, 0.0, fwd, mb.UPPER_RADIUS_FT ** 2 / 4),  # solid disc: r^2 / 4 about a diameter
              (inert, fwd, X_G, mb.MOTOR_RADIUS_FT ** 2 / 2),  # thin ring: r^2 / 2
              (grain, fwd, X_G, (mb.GRAIN_OUTER_RADIUS_FT ** 2 + bore2) / 4)]  # thick ring
    xs, ms, radial = [], [], []
    for m, a, b, k in bodies:
        edges = np.linspace(a, b, n + 1)
        xs.append(0.5 * (edges[1:] + edges[:-1]))
        ms.append(np.full(n, m / n))
        radial.append(np.full(n, m / n * k))
    x, m, rad = np.concatenate(xs), np.concatenate(ms), np.concatenate(radial)
    cg = float((m * x).sum() / m.sum())
    return float(m.sum()), cg, float((m * (x - cg) ** 2).sum() + rad.sum())


@pytest.mark.parametrize("consumed", [0.0, 18_957.4, 30_000.0])
def test_the_buildup_is_its_three_bodies(consumed):
    s = mb.stack(consumed)
    mass, cg, iyy = _sliced(consumed)
    assert s["mass_slug"] == pytest.approx(M0 - consumed, rel=1e-12) == pytest.approx(mass, rel=1e-12)
    assert s["cg_ft"] == pytest.approx(cg, abs=1e-6)
    assert s["Iyy"] == pytest.approx(iyy, rel=1e-6)  # the slices' own length adds (L/n)^2 / 12 each


def test_burning_the_motor_moves_the_buildups_cg_forward_and_the_data_cannot_be_met():
    c = mb.compare()
    lo, t60 = c["liftoff"], c["t60"]
    assert t60["buildup"]["cg_ft"] < lo["buildup"]["cg_ft"] < c["motor_span_ft"][0] + mb.MOTOR_LENGTH_FT / 2
    assert c["cg_travel_to_60s_ft"]["data"] == pytest.approx(242.81 - 220.31, abs=1e-6)
    # the data's anchors would need the upper part's cg inside the motor
    for k in ("liftoff", "t60"):
        assert c["motor_span_ft"][0] < c[k]["upper_cg_needed_ft"] < c["motor_span_ft"][1]
        moved = mb.stack(MP["propellant_consumed_slug"]["liftoff t60".split().index(k)],
                         upper_cg_ft=c[k]["upper_cg_needed_ft"])
        assert moved["cg_ft"] == pytest.approx(c[k]["data"]["cg_ft"], abs=1e-9)


def test_total_impulse_is_isp_times_the_propellant():
    imp = mb.total_impulse()
    assert imp["propellant_lb"] == pytest.approx(PROP * 32.174, rel=1e-6)  # integrated from the mass flow
    assert imp["total_impulse_lbf_s"] == pytest.approx(268.0 * imp["propellant_lb"], rel=1e-12)
    assert imp["ratio"] == pytest.approx(imp["propellant_lb"] / 1.385e6, rel=1e-12) and 0.78 < imp["ratio"] < 0.84
