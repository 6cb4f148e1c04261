"""The NMP filters redesigned for 4 Kd (analysis/filter_design.py): the search gives the sections the
gain-adjust scenario flies, of chapter 3's form, and they stabilise the 3.41 loop at 60 s where the
3.42-3.43 filters do not."""

from __future__ import annotations

import numpy as np
import pytest

from aresi_cosim.analysis import filter_design as fd
from aresi_cosim.analysis import pitch_plane as pp
from aresi_cosim.components.controller.filters import NMP_FILTERS
from aresi_cosim.orchestrator.aresi.system.scenarios import get_scenario

KP, KD = pp.TABLE_4_1_GAINS
G341 = pp.rigid_pitch_tf() + pp.flex_tf(pp.TABLE_3_1.Tc, "pitch")


def test_a_section_has_unit_dc_gain_and_right_half_plane_zeros():
    s = fd.section(6.0, 0.3, 7.0, 0.8)
    assert abs(s.response(0.0) - 1.0) < 1e-12
    zeros = np.roots([1.0, s.b1, s.b0])
    assert np.all(zeros.real > 0) and np.allclose(np.abs(zeros), 6.0)
    assert np.all(np.roots([1.0, s.a1, s.a0]).real < 0)


def test_the_closed_loop_poles_are_python_controls():
    loop = pp.loop_tf(G341, (KP, KD), filters=True)
    ours = np.sort_complex(fd.closed_loop_poles(G341, (KP, KD), NMP_FILTERS))
    assert np.allclose(ours, np.sort_complex(pp.closed_loop_poles(loop)), rtol=1e-7, atol=1e-9)


def test_with_4_kd_the_printed_filters_fail_and_the_redesign_holds_at_60_s():
    zeta, worst = fd.loop_damping(fd.closed_loop_poles(G341, (KP, 4 * KD), NMP_FILTERS))
    assert worst > 2.0 and zeta < 0
    zeta, worst = fd.loop_damping(fd.closed_loop_poles(G341, (KP, 4 * KD), fd.GAMMA4_SECTIONS))
    assert worst < -0.15 and zeta > 0.06


def test_the_scenario_flies_the_designed_sections():
    params = get_scenario("roll-drift-gain-adjust-flexible").parameters["controller"]
    assert params["mode"] == 2 and params["gamma"] == 4.0 and params["nmp_filters"] == 1
    for n, sec in zip((1, 3), fd.GAMMA4_SECTIONS):
        for c in ("k", "b1", "b0", "a1", "a0"):
            assert params[f"nmp{n}_{c}"] == pytest.approx(getattr(sec, c), rel=1e-12)


@pytest.mark.slow
def test_the_search_gives_the_shipped_design():
    d = fd.design(G341, (KP, 4 * KD))
    assert d["x"] == pytest.approx(list(fd.GAMMA4_X), abs=5e-4)
    assert d["min_damping"] == pytest.approx(0.0671, abs=5e-4)
