"""`aresi figures`: every figure of the dissertation is made or says why not; a selection writes real
PNGs and a manifest of all 121; the pitch-plane angles of Figure 2.8 agree with a direct computation."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi.figures import CAPTIONS, MAKERS, NOT_MADE, select
from aresi_cosim.orchestrator.cli import main


def test_every_figure_of_the_dissertation_is_made_or_says_why():
    assert len(CAPTIONS) == 121 and "2.15" not in CAPTIONS  # the dissertation has no Figure 2.15
    assert set(MAKERS) | set(NOT_MADE) == set(CAPTIONS)
    assert not set(MAKERS) & set(NOT_MADE)
    assert all(len(why) > 20 for why in NOT_MADE.values())
    assert len(MAKERS) >= 95
    # the result figures the model can make are made: every chapter-2 history, loci, the runs of 4-5, B
    for fig_id in ("2.8", "2.9", "2.11", "3.8", "3.21", "4.27", "4.28", "4.37", "4.25", "5.8", "B.1", "B.12"):
        assert fig_id in MAKERS, fig_id


def test_at_least_88_of_the_100_result_figures_reproduce_the_dissertations():
    """The result figures are those made; NOT_MADE holds diagrams, drawings and photographs. Each made
    figure is reproduced or a stand-in that says why: appendix B's input data and the surrogate tables
    of 2.10-2.11, drawn from our reference data, and B.3 from the design wind we fly. Each agrees with
    the dissertation or says why not: 3.17 (the weight under its samples), 3.21 (mu above 1) and 4.32
    (trajectories not identical)."""
    assert len(MAKERS) == 100
    reproduced = [i for i, m in MAKERS.items() if m.kind == "reproduced"]
    stand_ins = {i: m.stand_in for i, m in MAKERS.items() if m.kind == "stand-in"}
    assert len(reproduced) >= 88, sorted(stand_ins)
    assert set(stand_ins) == {f"B.{k}" for k in range(3, 13)} | {"2.10", "2.11"}
    assert all("our reference data in place of the dissertation's curve" in stand_ins[f"B.{k}"] for k in range(4, 13))
    assert all("stand in for the dissertation's tables" in stand_ins[i] for i in ("2.10", "2.11"))
    assert "caption only" in stand_ins["B.3"] and "design wind" in stand_ins["B.3"]
    assert {i for i, m in MAKERS.items() if m.disagrees} == {"3.17", "3.21", "4.32"}
    # section 2.4 shows the rigid vehicle; Figures 5.3-5.9 a run on M2 itself
    for k in (6, 7, 8, 9, 10, 11, 12, 13, 14, 16, 17, 18, 19, 20, 21, 22, 23):
        assert "scenario rigid" in MAKERS[f"2.{k}"].made_by, k
    for k in range(3, 10):
        assert MAKERS[f"5.{k}"].made_by.startswith("a run started on M2"), k
    # as the README counts them
    readme = " ".join((Path(__file__).resolve().parents[2] / "README.md").read_text().split())
    assert f"{len(MAKERS)} of its {len(CAPTIONS)}" in readme
    assert f"({len(reproduced)} `reproduced`; {len(stand_ins)} `stand-in`s" in readme


def test_a_selection_writes_its_pngs_and_the_whole_manifest(tmp_path, capsys):
    picked = ["3.3", "4.5", "4.11", "5.1", "5.2", "B.1", "B.5", "B.8", "3.8", "3.17"]
    assert main(["figures", "--out", str(tmp_path), "--only", ",".join(picked[:3]), *picked[3:], "--quiet"]) == 0
    entries = json.loads((tmp_path / "figures.json").read_text())
    assert [e["id"] for e in entries][:3] == ["1.1", "1.2", "1.3"] and len(entries) == 121
    by_id = {e["id"]: e for e in entries}
    for fig_id in picked:
        e = by_id[fig_id]
        assert e["made"] and e["file"] == f"fig_{fig_id.replace('.', '_')}.png" and e["caption"] == CAPTIONS[fig_id]
        assert e["kind"] == MAKERS[fig_id].kind and ("stand_in_because" in e) == (e["kind"] == "stand-in")
        data = (tmp_path / e["file"]).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 15_000, fig_id
    assert not by_id["2.12"]["made"] and by_id["2.12"]["made_by"]  # not selected: listed, not drawn
    assert not by_id["3.2"]["made"] and "drawing" in by_id["3.2"]["why"]
    assert by_id["3.2"]["kind"] == "not made" and by_id["B.5"]["kind"] == "stand-in"
    assert "caption only" in by_id["B.3"]["stand_in_because"] and not by_id["B.3"]["made"]
    # whether each agrees with the dissertation: not made, nothing to agree; 3.17 says why it does not
    assert by_id["3.2"]["agrees"] is None and by_id["3.3"]["agrees"] is True and "disagrees_because" not in by_id["3.3"]
    assert by_id["3.17"]["agrees"] is False and "below the envelope" in by_id["3.17"]["disagrees_because"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([by_id[i]["file"] for i in picked] + ["figures.json"])
    out = capsys.readouterr().out
    assert f"{len(picked)} of 121 figures" in out and "(8 reproduced, 2 stand-ins drawn from our reference data;" in out
    assert "1 disagree with the dissertation (3.17)" in out


@pytest.mark.parametrize("item, message", [("2.15", "has no Figure 2.15"), ("3.2", "is not made"),
                                           ("9", "has no Figure 9")])
def test_a_figure_that_cannot_be_drawn_is_one_line(tmp_path, capsys, item, message):
    assert main(["figures", "--out", str(tmp_path / "f"), "--only", item]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"--only {item}:" in err and message in err
    assert not (tmp_path / "f").exists()


def test_chapters_select_their_figures():
    assert select(["5"]) == [f"5.{k}" for k in range(1, 25)]
    assert select(["B"]) == [f"B.{k}" for k in range(1, 13)]


@pytest.mark.slow
def test_pitch_plane_angles_of_figure_2_8():
    """Pitch is the body axis's angle from the local vertical of the pad (its up axis turning with the
    Earth), computed here directly from the quaternion; roll and yaw are 0 on the pad before the roll
    program, and yaw stays small in a gravity turn in the plane."""
    from aresi_cosim.components.common.quaternion import dcm_from_quat
    from aresi_cosim.components.vehicle import earth
    from aresi_cosim.orchestrator.aresi.figures.ascent import pitch_plane_angles_deg
    from aresi_cosim.orchestrator.aresi.runs.runner import run
    res = run("nominal", stop_time=100.0, backend="inprocess")
    ang = pitch_plane_angles_deg(res)
    r0 = np.array([res[f"vehicle.r_eci_{a}"][0] for a in "xyz"])
    _, lat = earth.geodetic_altitude(*r0)
    lon0 = float(np.arctan2(r0[1], r0[0]))
    for k in range(0, len(res.time), 500):
        up = earth.launch_pad_axes(lat, lon0 + earth.OMEGA_EARTH_RAD_S * (res.time[k] - res.time[0]))[0]
        body_x = dcm_from_quat([res[f"vehicle.q{i}"][k] for i in (1, 2, 3, 4)])[0]
        tilt = np.degrees(np.arccos(np.clip(body_x @ up, -1, 1)))
        # body x in the 3-2-1 frame is (cos theta cos psi, cos theta sin psi, -sin theta), its first axis up
        th, psi = np.radians(ang[k, 1]), np.radians(ang[k, 2])
        assert np.degrees(np.arccos(np.cos(th) * np.cos(psi))) == pytest.approx(tilt, abs=0.01), res.time[k]
    late = res.time > 30.0
    assert np.abs(ang[late, 2]).max() < 1.0 and 40.0 < ang[-1, 1] < 85.0
