"""`aresi analyze linearize|hoelkner|rolldrift|mu`: each writes its JSON with the numbers the
analysis tests check, and its figures."""

from __future__ import annotations

import json

import pytest

from aresi_cosim.orchestrator.cli import main


@pytest.mark.parametrize("name, files", [
    ("linearize", ["linearize.json", "linearize.png"]),
    ("hoelkner", ["hoelkner.json", "hoelkner.png"]),
    ("rolldrift", ["rolldrift.json", "rolldrift_criterion.png"]),
])
def test_analyze_command_writes_its_files(tmp_path, capsys, name, files):
    out = tmp_path / name
    assert main(["analyze", name, "--out", str(out)]) == 0
    for f in files:
        assert (out / f).stat().st_size > 1000, f
    data = json.loads((out / files[0]).read_text())
    if name == "linearize":
        assert data["agreement"]["A_relative_frobenius"] < 1e-3
        assert data["table31_through_c30"]["M_alpha_per_s2"] == pytest.approx(0.3807, rel=0.01)
    elif name == "hoelkner":
        assert data["drift-minimum K3 (3.28)"]["steady_drift_ratio"] == pytest.approx(-0.01467, rel=1e-3)
        assert data["load-minimum K1 = 0 (3.33)"]["stable"] is False
        assert data["PD (Table 4.1), K3 = 0"]["steady_drift_ratio"] == pytest.approx(-1.0)
    else:
        assert data["q4e_critical_t60"] == pytest.approx(0.6300, abs=1e-3)
        assert data["table_5_2"]["R"] == pytest.approx(0.05979, rel=1e-3)


@pytest.mark.slow
def test_analyze_mu_on_a_coarser_grid(tmp_path):
    """The command's own path with a 300-point grid (the refinement around the peak still finds it)."""
    from aresi_cosim.analysis.robust import analyze
    paths = analyze(tmp_path, progress=lambda m: None, points=300)
    data = json.loads(paths[0].read_text())
    assert 1.0 < data["printed_w_i"]["peak_upper"] < 1.05
    assert data["printed_w_i"]["peak_lower"] <= data["printed_w_i"]["peak_upper"] * (1 + 1e-6)
    assert data["destabilising_delta_at_peak"]["scale"] < 1.0
    assert all(p.stat().st_size > 1000 for p in paths[1:])
