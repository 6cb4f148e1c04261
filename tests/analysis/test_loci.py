"""`aresi analyze loci`: root loci 3.4, 3.9, 3.10 with Bode plots and margins, checked against
python-control's own closed loop."""

import json

import control as ct
import numpy as np

from aresi_cosim.analysis.loci import CASES, locus
from aresi_cosim.orchestrator.cli import main


def test_loci_json_and_figures(tmp_path):
    assert main(["analyze", "loci", "--out", str(tmp_path)]) == 0
    d = json.loads((tmp_path / "loci.json").read_text())
    for name in CASES:
        assert (tmp_path / f"rootlocus_{name}.png").stat().st_size > 10_000
        assert (tmp_path / f"bode_{name}.png").exists()
    bad = sorted(round(abs(im)) for re, im in d["flex_no_filters"]["unstable_poles_k1"])
    assert len(bad) == 4 and bad[0] == bad[1] and 4 <= bad[0] <= 8 and 24 <= bad[2] <= 30  # modes 1 and 3
    assert d["flex_nmp_filters"]["unstable_poles_k1"] == [] and d["rigid"]["unstable_poles_k1"] == []
    assert d["flex_nmp_filters_flown"]["unstable_poles_k1"] == []  # the loop as flown, with the pitch integral


def test_locus_at_unit_gain_is_python_controls_closed_loop():
    for name, (_, _, make) in CASES.items():
        loop = make()
        ours = np.sort_complex(locus(loop, [1.0])[0])
        theirs = np.sort_complex(ct.poles(ct.feedback(loop, 1)))
        np.testing.assert_allclose(ours, theirs, rtol=1e-6, atol=1e-8, err_msg=name)
