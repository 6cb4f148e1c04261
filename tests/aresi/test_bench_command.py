"""`aresi bench` runs end to end and reports every figure (a smoke test: the speed targets
themselves are read from a full bench run, never asserted in a timed test)."""

import json

import pytest

from aresi_cosim.orchestrator.cli import main

pytestmark = pytest.mark.slow  # the benchmark flies the ascent several times


def test_bench_reports_every_measure(fmu_dir, tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--repeats", "1", "--stop-time", "0.5", "--fmu-dir", str(fmu_dir), "--out", str(out),
                 "--mc-runs", "2", "--quiet"]) == 0
    r = json.loads(out.read_text())
    for key in ("fmu_wall_s", "fmu_real_time_factor", "inprocess_wall_s", "floor_wall_s", "libcosim_wall_s",
                "ratio_fmu_to_inprocess", "master_us_per_step_aresi", "master_us_per_step_floor", "peak_rss_mb",
                "ratio_fmu_to_floor", "fmu_sparse_output_wall_s", "mc_runs_per_min_per_worker",
                "mc_parallel_efficiency_2", "fmu_wall_s_pythonfmu", "floor_wall_s_pythonfmu",
                "ratio_fmu_to_inprocess_pythonfmu", "c_host_system_fmu_loop_s", "c_host_system_fmu_total_s",
                "fmu3_wall_s", "ratio_fmu3_to_fmu"):
        assert isinstance(r[key], float) and r[key] > 0, key
    assert set(r["per_step_us"]) == {"vehicle", "guidance", "controller", "rcs", "flex"}
    # the breakdown accounts for time inside the FMUs: the vehicle steps cost more than the trivial RCS's
    assert r["per_step_us"]["vehicle"]["do_step"] > r["per_step_us"]["rcs"]["do_step"]
    assert r["ratio_fmu_to_floor"] == pytest.approx(r["fmu_wall_s"] / r["floor_wall_s"])
    mc = r["montecarlo"]
    assert mc["workers_1"]["failed"] == 0 and mc["workers_2"]["failed"] == 0
    assert r["mc_parallel_efficiency_2"] == pytest.approx(mc["workers_1"]["wall_s"] / (2 * mc["workers_2"]["wall_s"]))
    assert r["vehicle_step"] == {"in_process": "compiled", "why": "_compiled_step.abi3.so", "fmu": "compiled",
                                 "fmu_carries_compiled_step": True}
    assert r["c_host_steps"] == 50  # the C host stepped the system FMU to the stop time
    assert r["c_host_system_fmu_total_s"] > r["c_host_system_fmu_loop_s"]
    for key in ("per_call_us_floor_rcs", "per_call_us_floor_rcs_pythonfmu"):
        calls = r[key]
        assert set(calls) == {"fmi2GetReal", "fmi2SetReal", "fmi2DoStep", "fmi2GetReal_through_fmpy_method"}
        assert all(isinstance(v, float) and 0 < v < 1e4 for v in calls.values()), calls
    text = capsys.readouterr().out
    assert "(9) one call into a trivial FMU (us):" in text and "fast path: GetReal by fmpy's method" in text
    assert "pythonfmu: GetReal / SetReal / DoStep" in text and "(10) C host, AresISystem.fmu" in text
    assert "the vehicle steps in C in-process (_compiled_step.abi3.so) and in C in its FMU" in text
    assert "real-time factor" in text and "parallel efficiency on 2 workers" in text
    assert "the FMI 3.0 FMUs (s)" in text and r["ratio_fmu3_to_fmu"] == pytest.approx(r["fmu3_wall_s"] / r["fmu_wall_s"])
