"""The bad-input matrix, direct FMI calls: a C host with no Python in it (tests/fmus/hosts) calls our
FMUs as any C/C++ tool would, with values and value references that the model description forbids.
Each must get fmi2Error and exactly one error message naming the call, the variable and the rule,
leave the instance as it was (the next step succeeds and the value is unchanged), and the host must
exit with status 0."""

from __future__ import annotations

import re

import pytest

from tests.fmus.c_host import run_cases, unpack


@pytest.fixture(scope="module")
def any_fmus(any_host, fmu_dir, tmp_path_factory):
    root = tmp_path_factory.mktemp(f"unpacked{any_host.fmi}")
    return {n: unpack(any_host.fmu(fmu_dir, n), root / n) for n in ("AresiRCS", "AresiVehicle")}


BEFORE, RUNNING = "before initialization", "while stepping"
CASES = [
    # (id, FMU, when, command with {vr:NAME}, pattern of the one message)
    ("set-an-output", "AresiRCS", RUNNING, "setr 0 {vr:T_rcs} 1", r"fmi2SetReal: x\.T_rcs cannot be set in the state "
     r"'step complete': it is an output"),
    ("set-an-output-early", "AresiRCS", BEFORE, "setr 0 {vr:T_rcs} 1", r"x\.T_rcs cannot be set in the state "
     r"'instantiated': it is an output"),
    ("set-an-unknown-reference", "AresiRCS", RUNNING, "setr 0 9999 1",
     r"fmi2SetReal: no Real variable has the value reference 9999"),
    ("get-an-unknown-reference", "AresiRCS", RUNNING, "getr 0 9999",
     r"fmi2GetReal: no Real variable has the value reference 9999"),
    ("set-an-integer-on-a-real", "AresiRCS", RUNNING, "seti 0 {vr:T_max} 1",
     r"fmi2SetInteger: no Integer variable has the value reference \d+"),
    ("set-a-real-on-an-integer", "AresiVehicle", BEFORE, "setr 0 {vr:tvc_order} 1",
     r"fmi2SetReal: no Real variable has the value reference \d+"),
    ("get-a-real-of-an-integer", "AresiVehicle", RUNNING, "getr 0 {vr:tvc_order}",
     r"fmi2GetReal: no Real variable has the value reference"),
    ("input-nan", "AresiRCS", RUNNING, "setr 0 {vr:T_rcs_cmd} nan", r"x\.T_rcs_cmd = nan: not a finite number"),
    ("input-inf", "AresiRCS", RUNNING, "setr 0 {vr:T_rcs_cmd} inf", r"x\.T_rcs_cmd = inf: not a finite number"),
    ("input-nan-early", "AresiVehicle", BEFORE, "setr 0 {vr:delta_y_cmd} nan", r"x\.delta_y_cmd = nan: not a finite"),
    ("parameter-minus-inf", "AresiRCS", BEFORE, "setr 0 {vr:T_max} -inf", r"x\.T_max = -inf: not a finite number"),
    ("tunable-below-min", "AresiRCS", RUNNING, "setr 0 {vr:T_max} -5000",
     r"fmi2SetReal: x\.T_max = -5000: below its declared minimum 0"),
    ("parameter-below-min", "AresiVehicle", BEFORE, "setr 0 {vr:thrust_scale} -1",
     r"x\.thrust_scale = -1: below its declared minimum 0"),
    ("fixed-while-stepping", "AresiVehicle", RUNNING, "setr 0 {vr:thrust_scale} 0.5",
     r"x\.thrust_scale cannot be set in the state 'step complete': it is a fixed parameter"),
    ("integer-above-max", "AresiVehicle", BEFORE, "seti 0 {vr:tvc_order} 3",
     r"fmi2SetInteger: x\.tvc_order = 3: above its declared maximum 2"),
    ("integer-below-min", "AresiVehicle", BEFORE, "seti 0 {vr:tvc_order} -1", r"x\.tvc_order = -1: below its declared"),
    ("integer-fixed-while-stepping", "AresiVehicle", RUNNING, "seti 0 {vr:tvc_order} 1",
     r"x\.tvc_order cannot be set in the state 'step complete': it is a fixed parameter"),
    ("output-in-initialization", "AresiVehicle", "in initialization", "setr 0 {vr:altitude} 5",
     r"x\.altitude cannot be set in the state 'initialization mode': it is an output"),
]


def case_script(case, u) -> list:
    """The case's calls on a new instance "x" of u: the bad call before, during or after initialization,
    an output read around it, a step after it."""
    _, _, when, command, _ = case
    bad = command.replace("{vr:", "{").format(**u.vr)
    probe = u.outputs[0]
    head = [f"inst 0 x {u.guid} 0"]
    init = ["setup 0 0", "enter 0"]
    if when == BEFORE:
        script = head + [bad] + init + ["exit 0"]
    elif when == "in initialization":
        script = head + init + [bad, "exit 0"]
    else:
        script = head + init + ["exit 0", "step 0 0 0.01", f"getr 0 {u.vr[probe]}", bad]
    return script + [f"getr 0 {u.vr[probe]}", "step 0 0.01 0.01", "free 0"]


@pytest.fixture(scope="module")
def call_runs(any_host, any_fmus, tmp_path_factory):
    """Every case, each on an instance of its own, in one host process per FMU."""
    runs = {}
    for name, u in any_fmus.items():
        mine = {c[0]: case_script(c, u) for c in CASES if c[1] == name}
        runs.update(run_cases(any_host, [f"load 0 {u.dir} {u.id}"], mine, tmp_path_factory.mktemp(name)))
    return runs


@pytest.mark.parametrize("case", CASES, ids=lambda c: c[0])
def test_a_forbidden_call_gets_an_error_one_message_and_changes_nothing(case, any_host, call_runs, any_fmus):
    _, name, when, command, pattern = case
    bad = command.replace("{vr:", "{").format(**any_fmus[name].vr)
    run = call_runs[case[0]]
    assert run.returncode == 0, run.stderr[-2000:]
    cmd = bad.split()[0]
    statuses = [ln.split()[2] for ln in run.lines if ln.split()[:1] == [cmd]]
    assert statuses.count("3") == 1 and set(statuses) <= {"0", "3"}, run.lines  # fmi2Error for the bad call only
    errors = run.logs(r"^LOG x [34] ")
    assert len(errors) == 1, errors
    assert re.search(any_host.says(pattern), errors[0]), errors[0]
    assert run.calls("step")[-1] == "0", run.lines  # the instance goes on
    if when == RUNNING:  # and the refused call changed nothing
        reads = [ln.split()[3] for ln in run.lines if ln.startswith("getr") and ln.split()[2] == "0"]
        assert reads[0] == reads[1], run.lines
