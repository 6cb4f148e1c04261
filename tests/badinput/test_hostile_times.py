"""Times a host hands in: an experiment that stops before it starts, a communication point or step
size that is not finite, a negative step, a step from a time before the model's. Each is refused
with a message naming the call and the values, on every role and on both of the loader's paths,
and the instance goes on: a good step afterwards runs."""

from __future__ import annotations

import pytest

from tests.fmus.c_host import compile_host, run_host, unpack

ROLES = ["AresiVehicle", "AresiGuidance", "AresiController", "AresiRCS", "AresiFlex"]
OK, DISCARD, ERROR = "0", "2", "3"


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    return compile_host(tmp_path_factory.mktemp("host"))


@pytest.fixture(scope="module")
def roles(fmu_dir, tmp_path_factory):
    root = tmp_path_factory.mktemp("roles")
    return {n: unpack(fmu_dir / f"{n}.fmu", root / n) for n in ROLES}


def start(u):
    return [f"load 0 {u.dir} {u.id}", f"inst 0 x {u.guid} 0"]


@pytest.mark.parametrize("fast", ["1", "0"])
@pytest.mark.parametrize("role", ROLES)
def test_an_experiment_that_stops_before_it_starts_is_refused(role, fast, host, roles, tmp_path):
    u = roles[role]
    run = run_host(host, [*start(u), "setupto 0 10 5", "setupto 0 nan 5", "setupto 0 0 nan", "setup 0 inf",
                          "setupto 0 0 5", "enter 0", "exit 0", "step 0 0 0.01", "free 0"],
                   tmp_path, env={"ARESI_LOADER_FAST_PATH": fast})
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("setupto") == [ERROR, ERROR, ERROR, OK] and run.calls("setup") == [ERROR], run.lines
    assert run.calls("step") == [OK], run.lines
    errors = run.logs(r" 3 ")
    assert any("startTime 10 s, stopTime 5 s" in e for e in errors), errors
    assert any("startTime inf s is not finite" in e for e in errors), errors


@pytest.mark.parametrize("fast", ["1", "0"])
@pytest.mark.parametrize("role", ROLES)
def test_a_step_time_that_is_not_finite_or_negative_is_refused_and_changes_nothing(role, fast, host, roles, tmp_path):
    u = roles[role]
    run = run_host(host, [*start(u), "setup 0 0", "enter 0", "exit 0", "step 0 nan 0.01", "step 0 inf 0.01",
                          "step 0 0 nan", "step 0 0 inf", "step 0 0 -0.01", "step 0 0 0.01", "step 0 0.01 0.01",
                          "free 0"], tmp_path, env={"ARESI_LOADER_FAST_PATH": fast})
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("step") == [ERROR] * 5 + [OK, OK], run.lines
    errors = run.logs(r" 3 ")
    assert len(errors) == 5, errors
    assert all("fmi2DoStep: currentCommunicationPoint" in e for e in errors), errors
    assert any("currentCommunicationPoint nan s, communicationStepSize 0.01 s" in e for e in errors), errors


@pytest.mark.parametrize("fast", ["1", "0"])
@pytest.mark.parametrize("role", ROLES)
def test_a_step_from_before_the_models_time_is_discarded_with_both_times(role, fast, host, roles, tmp_path):
    """The host's clock went back without restoring a state: the model would integrate from its own
    state as if from that time. The instance stays where it was; a state restored to an earlier time
    is what a host that means to go back does, and that runs."""
    u = roles[role]
    run = run_host(host, [*start(u), "setup 0 0", "enter 0", "exit 0", "getstate 0 1", "step 0 0 0.01",
                          "step 0 0.02 0.01", "step 0 0.01 0.01", "setstate 0 1", "step 0 0 0.01", "free 0"],
                   tmp_path, env={"ARESI_LOADER_FAST_PATH": fast})
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("step") == [OK, OK, DISCARD, OK], run.lines
    assert any("a step from t = 0.01 s, but the model is at t = 0.03 s" in e for e in run.logs(r" 3 ")), run.lines
