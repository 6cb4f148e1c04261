"""Runs kept for reuse (ARESI_RUN_CACHE): read back only for the same inputs and code, identical to a
run flown afresh, and never for a run that streams, reports progress or is timed."""

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi import run
from aresi_cosim.orchestrator.aresi.runs import run_cache


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(run_cache.ENV, str(tmp_path / "runs"))
    return tmp_path / "runs"


def kept(folder):
    return sorted(p.name for p in folder.glob("*.npz"))


def test_a_run_asked_for_again_is_read_back_and_equals_one_flown_afresh(cache):
    first = run("nominal", stop_time=1.0, backend="inprocess")
    assert len(kept(cache)) == 1
    again = run("nominal", stop_time=1.0, backend="inprocess")
    assert len(kept(cache)) == 1
    assert again.wall_time_s == first.wall_time_s  # read back, not flown: a flight has its own wall time
    fresh = run("nominal", stop_time=1.0, reuse=False, backend="inprocess")
    assert fresh.wall_time_s != first.wall_time_s
    assert set(fresh.columns) == set(again.columns)
    for k in fresh.columns:
        assert np.array_equal(fresh[k], again[k]), k
    assert np.array_equal(fresh.time, again.time)


def test_other_inputs_or_other_code_are_another_run(cache, monkeypatch):
    run("nominal", stop_time=0.5, backend="inprocess")
    run("nominal", stop_time=0.5, overrides={"controller": {"Kiy": 0.0}}, backend="inprocess")
    run("rigid", stop_time=0.5, backend="inprocess")
    assert len(kept(cache)) == 3
    monkeypatch.setattr(run_cache, "source_digest", lambda: "another version of the code")
    run("nominal", stop_time=0.5, backend="inprocess")
    assert len(kept(cache)) == 4


def test_a_run_asked_for_in_python_is_not_read_back_from_one_flown_in_c(cache, monkeypatch):
    from aresi_cosim.components.vehicle import compiled_step
    monkeypatch.delenv(compiled_step.ENV_VAR, raising=False)
    auto = compiled_step.status()[0]  # "compiled" where the C step is built, else "python"
    run("nominal", stop_time=0.2, backend="inprocess")
    monkeypatch.setenv(compiled_step.ENV_VAR, "python")
    run("nominal", stop_time=0.2, backend="inprocess")
    assert len(kept(cache)) == (2 if auto == "compiled" else 1)
    run("nominal", stop_time=0.2, backend="inprocess")
    assert len(kept(cache)) == (2 if auto == "compiled" else 1)


def test_streamed_timed_or_reported_runs_are_always_flown(cache):
    seen = []
    run("nominal", stop_time=0.2, progress=lambda t, t_stop: seen.append(t), backend="inprocess")
    run("nominal", stop_time=0.2, reuse=False, backend="inprocess")
    run("nominal", stop_time=0.2, keep=False, backend="inprocess")
    assert kept(cache) == [] and seen


def test_without_the_variable_nothing_is_kept(tmp_path, monkeypatch):
    monkeypatch.delenv(run_cache.ENV, raising=False)
    assert run_cache.folder() is None
    calls = []
    assert run_cache.cached("x", {}, lambda: calls.append(1) or 7) == 7
    assert run_cache.cached("x", {}, lambda: calls.append(1) or 7) == 7 and calls == [1, 1]


def test_a_file_named_as_the_folder_is_one_clear_error(tmp_path, monkeypatch):
    f = tmp_path / "afile"
    f.write_text("mine")
    monkeypatch.setenv(run_cache.ENV, str(f))
    from aresi_cosim.orchestrator.cosim.errors import InvalidInput
    with pytest.raises(InvalidInput, match=r"ARESI_RUN_CACHE=.*afile: cannot keep runs there"):
        run("nominal", stop_time=0.1, backend="inprocess")
    assert f.read_text() == "mine"


def test_a_component_given_as_an_fmu_file_is_always_flown(cache, tmp_path, fmu_dir):
    """The code digest covers the package's own components, not a binary a scenario names."""
    sc = tmp_path / "own_rcs.toml"
    sc.write_text(f'description = "the RCS from a file"\nstop_time = 0.2\n\n[components]\n'
                  f'rcs = "{fmu_dir / "AresiRCS.fmu"}"\n')
    run(str(sc), backend="inprocess")
    assert kept(cache) == []
    run("nominal", stop_time=0.2, backend="inprocess")
    assert len(kept(cache)) == 1


def test_overrides_flat_or_nested_and_events_as_dicts_fly_the_same():
    """One flat form, {"vehicle.thrust_scale": 1.05}, as the CLI's --param and the Monte Carlo specs
    write it; the nested one of older code is the same run; events= adds events as a scenario writes
    them, and a bad one is named."""
    import numpy as np
    from aresi_cosim.orchestrator.cosim.errors import InvalidInput
    from aresi_cosim.orchestrator.cosim.master import Event
    flat = run("nominal", stop_time=0.5, overrides={"vehicle.thrust_scale": 1.05}, reuse=False, backend="inprocess")
    nested = run("nominal", stop_time=0.5, overrides={"vehicle": {"thrust_scale": 1.05}}, reuse=False, backend="inprocess")
    plain = run("nominal", stop_time=0.5, reuse=False, backend="inprocess")
    np.testing.assert_array_equal(flat["vehicle.altitude"], nested["vehicle.altitude"])
    assert flat["vehicle.altitude"][-1] != plain["vehicle.altitude"][-1]
    a = run("nominal", stop_time=0.5, events=[{"time": 0.2, "set": "rcs.T_disturbance", "value": 5000.0}], reuse=False, backend="inprocess")
    b = run("nominal", stop_time=0.5, events=[Event(0.2, "rcs", "T_disturbance", 5000.0)], reuse=False, backend="inprocess")
    assert a.events == b.events == [{"time_s": 0.2, "target": "rcs.T_disturbance", "value": 5000.0}]
    np.testing.assert_array_equal(a["vehicle.p"], b["vehicle.p"])
    with pytest.raises(InvalidInput, match=r"events\[0\]: set 'T_max': expected"):
        run("nominal", stop_time=0.5, events=[{"time": 0.2, "set": "T_max", "value": 0.0}], reuse=False, backend="inprocess")
    with pytest.raises(InvalidInput, match=r"overrides: 'thrust_scale': expected \"INSTANCE.VARIABLE\""):
        run("nominal", stop_time=0.5, overrides={"thrust_scale": 1.0}, reuse=False, backend="inprocess")


def test_a_kept_file_is_data_only_and_a_planted_pickle_runs_nothing(cache, tmp_path, capsys):
    """Anyone who can write into the cache folder must not run code in the next run: a pickle planted
    under a kept run's name is refused as data, said in one line, and the run flown again."""
    import pickle

    first = run("nominal", stop_time=0.3, backend="inprocess")
    (kept_file,) = cache.glob("run-*.npz")
    marker = tmp_path / "pwned"

    class Payload:
        def __reduce__(self):
            return (open, (str(marker), "w"))

    kept_file.write_bytes(pickle.dumps(Payload()))
    again = run("nominal", stop_time=0.3, backend="inprocess")
    assert not marker.exists()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ARESI_RUN_CACHE" in err and "computing it again" in err, err
    assert again.wall_time_s != first.wall_time_s  # flown again
    np.testing.assert_array_equal(again["vehicle.altitude"], first["vehicle.altitude"])
    # and the file is a good one again
    assert run_cache.read(kept_file).wall_time_s == again.wall_time_s


@pytest.mark.parametrize("damage", ["empty", "cut", "garbage", "class", "tree"])
def test_a_damaged_kept_file_is_computed_again_and_said(damage, cache, capsys):
    calls = []

    def compute():
        calls.append(1)
        return {"w": np.linspace(0.0, 1.0, 5), "peak": (1.25, 3), 4: None, "names": ["a", "b"]}

    got = run_cache.cached("x", {"k": 1}, compute)
    (path,) = cache.glob("x-*.npz")
    data = path.read_bytes()
    if damage == "empty":
        path.write_bytes(b"")
    elif damage == "cut":
        path.write_bytes(data[: len(data) // 2])
    elif damage == "garbage":
        path.write_bytes(b"\x00\x01not an archive" * 40)
    else:  # a well-formed archive whose tree names a class or node outside the codec
        tree = {"O": "Popen", "attrs": {"D": []}} if damage == "class" else {"X": 1}
        with open(path, "wb") as f:
            import json
            np.savez(f, tree=np.frombuffer(json.dumps(tree).encode(), np.uint8))
    capsys.readouterr()
    again = run_cache.cached("x", {"k": 1}, compute)
    assert calls == [1, 1]
    assert "computing it again" in capsys.readouterr().err
    np.testing.assert_array_equal(again["w"], got["w"])
    assert again["peak"] == (1.25, 3) and again[4] is None and again["names"] == ["a", "b"]
    assert run_cache.cached("x", {"k": 1}, compute)["peak"] == (1.25, 3) and calls == [1, 1]  # kept again


def test_a_string_column_and_the_attributes_of_a_run_survive_the_codec(cache):
    from aresi_cosim.orchestrator.cosim.system import Results
    r = Results("s", np.arange(3.0), {"a.x": np.array([1.0, np.nan, np.inf]),
                                       "a.s": np.array(["x", "caf\u00e9", ""], object)}, 0.5, 0.1,
                types={"a.s": "String"})
    r.stopped = (0.2, "loss of control")
    back = run_cache.cached("r", {}, lambda: r)
    back = run_cache.cached("r", {}, lambda: pytest.fail("read back expected"))
    assert isinstance(back, Results) and back.stopped == (0.2, "loss of control")
    np.testing.assert_array_equal(back["a.x"], r["a.x"])
    assert list(back["a.s"]) == ["x", "caf\u00e9", ""] and back.types == {"a.s": "String"}
