"""Times a host hands in: an experiment that stops before it starts, a communication point or step
size that is not finite, a negative step, a step from a time before the model's. Each is refused
with a message naming the call and the values, on every role and on both of the loader's paths,
and the instance goes on: a good step afterwards runs. One host process per path runs, for each role
in turn, the three parts on one instance, reset between them."""

from __future__ import annotations

import pytest

from tests.fmus.c_host import run_cases

ROLES = ["AresiVehicle", "AresiGuidance", "AresiController", "AresiRCS", "AresiFlex"]
OK, DISCARD, ERROR = "0", "2", "3"

# 1. setupExperiment: stop before start, start not finite, stop not finite, start infinite; then a good one
SETUP = ["setupto 0 10 5", "setupto 0 nan 5", "setupto 0 0 nan", "setup 0 inf", "setupto 0 0 5", "enter 0", "exit 0",
         "step 0 0 0.01"]
#    FMI 3.0 takes the times with fmi3EnterInitializationMode: the same four refused there, then the good one
SETUP3 = ["setupto 0 10 5", "enter 0", "setupto 0 nan 5", "enter 0", "setupto 0 0 nan", "enter 0", "setup 0 inf", "enter 0",
          "setupto 0 0 5", "enter 0", "exit 0", "step 0 0 0.01"]
# 2. doStep: t NaN, t infinite, h NaN, h infinite, h negative (each refused, the instance unchanged), then two
#    good steps from where it is
STEPS = ["setup 0 0", "enter 0", "exit 0", "step 0 nan 0.01", "step 0 inf 0.01", "step 0 0 nan", "step 0 0 inf",
         "step 0 0 -0.01", "step 0 0 0.01", "step 0 0.01 0.01"]
# 3. a step from before the model's time (the host's clock went back without restoring a state) is
#    discarded; a state restored to an earlier time, which is how a host goes back, runs
BACK = ["setup 0 0", "enter 0", "exit 0", "getstate 0 1", "step 0 0 0.01", "step 0 0.02 0.01", "step 0 0.01 0.01",
        "setstate 0 1", "step 0 0 0.01"]


@pytest.fixture(scope="module")
def time_runs(any_host, any_roles, tmp_path_factory):
    """{path: {role: its HostRun}}, each path's roles in one host process."""
    return {fast: run_cases(any_host, [], {
        role: [f"load 0 {any_roles[role].dir} {any_roles[role].id}", f"inst 0 x {any_roles[role].guid} 0",
               *(SETUP if any_host.fmi == 2 else SETUP3), "reset 0",
               *STEPS, "reset 0", *BACK, "free 0"] for role in ROLES},
        tmp_path_factory.mktemp(f"times-{fast}"), env={"ARESI_LOADER_FAST_PATH": fast}) for fast in ("1", "0")}


@pytest.mark.parametrize("fast", ["1", "0"])
@pytest.mark.parametrize("role", ROLES)
def test_times_that_cannot_be_flown_are_refused_and_the_instance_goes_on(role, fast, any_host, time_runs):
    run = time_runs[fast][role]
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("reset") == [OK, OK], run.lines
    if any_host.fmi == 2:
        assert run.calls("setupto") == [ERROR, ERROR, ERROR, OK] and run.calls("setup") == [ERROR, OK, OK], run.lines
        assert run.calls("enter") == [OK, OK, OK], run.lines
    else:
        assert run.calls("enter") == [ERROR, ERROR, ERROR, ERROR, OK, OK, OK], run.lines
    assert run.calls("step") == [OK] + [ERROR] * 5 + [OK, OK] + [OK, OK, DISCARD, OK], run.lines
    errors = run.logs(r" 3 ")
    setup_errors = [e for e in errors if any_host.says("fmi2SetupExperiment") in e]
    step_errors = [e for e in errors if any_host.says("fmi2DoStep: currentCommunicationPoint") in e]
    assert len(setup_errors) == 4 and len(step_errors) == 5, errors
    assert any("startTime 10 s, stopTime 5 s" in e for e in setup_errors), setup_errors
    assert any("startTime inf s is not finite" in e for e in setup_errors), setup_errors
    assert any("currentCommunicationPoint nan s, communicationStepSize 0.01 s" in e for e in step_errors), step_errors
    assert any("a step from t = 0.01 s, but the model is at t = 0.03 s" in e for e in errors), run.lines
