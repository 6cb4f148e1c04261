"""The FMI 3.0 twins of our FMUs in a host with no Python in it: a plain C program
(tests/fmus/hosts/fmi3_host.c), started with an empty environment, as an FMI 3.0 C/C++ tool would load
them. Each gives the numbers its FMI 2.0 twin gives in the FMI 2.0 host, to the last bit; what FMI
3.0 or these FMUs do not allow is refused with fmi3Error and a message naming the FMI 3.0 call, and
the host exits 0. The misuses the FMI 2.0 host tries run on both hosts (the any_host fixture:
tests/fmus/test_c_host.py, tests/badinput); here are the cases only FMI 3.0 has."""

from __future__ import annotations

import re

import numpy as np
import pytest

from aresi_cosim.orchestrator.aresi import fmu_specs

from .c_host import run_cases, run_host, unpack

NAMES = [spec.fmu_name for spec in fmu_specs()]
STEPS, H = 100, 0.01


@pytest.fixture(scope="module")
def unpacked3(fmu_dir, tmp_path_factory):
    root = tmp_path_factory.mktemp("unpacked3")
    return {name: (unpack(fmu_dir / "fmi3" / f"{name}.fmu", root / "3" / name),
                   unpack(fmu_dir / f"{name}.fmu", root / "2" / name)) for name in NAMES}


def lifecycle3(slot, u, name="inst", logging=0):
    return [f"load {slot} {u.dir} {u.id}", f"inst {slot} {name} {u.guid} {logging}", f"enter {slot} 0",
            f"exit {slot}"]


@pytest.mark.parametrize("name", NAMES)
def test_each_fmi3_fmu_runs_in_a_c_host_and_gives_its_fmi2_twins_numbers(host, host3, unpacked3, tmp_path, name):
    u3, u2 = unpacked3[name]
    vrs = " ".join(str(u2.vr[n]) for n in u2.outputs)
    run3 = run_host(host3, [*lifecycle3(0, u3), f"run 0 0 {H} {STEPS} {tmp_path / 'three.csv'} {vrs}", "term 0",
                            "free 0"], tmp_path)
    run2 = run_host(host, [f"load 0 {u2.dir} {u2.id}", f"inst 0 inst {u2.guid} 0", "setup 0 0", "enter 0", "exit 0",
                           f"run 0 0 {H} {STEPS} {tmp_path / 'two.csv'} {vrs}", "term 0", "free 0"], tmp_path)
    for run in (run3, run2):
        assert run.returncode == 0 and run.lines[-1] == "END", (run.lines[-5:], run.stderr[-2000:])
    assert run3.lines[0].endswith(" ok 3.0")  # fmi3GetVersion
    assert run3.calls("inst") == ["ok"] and run3.calls("run") == ["0"] and run3.calls("term") == ["0"]
    three, two = (np.loadtxt(tmp_path / f, delimiter=",", ndmin=2) for f in ("three.csv", "two.csv"))
    assert three.shape == (STEPS, 1 + len(u2.outputs))
    np.testing.assert_array_equal(three, two)
    assert (tmp_path / "three.csv").read_bytes() == (tmp_path / "two.csv").read_bytes()


def test_time_reads_the_last_completed_step_and_state_and_serialization_round_trip(host3, unpacked3, tmp_path):
    u3, _ = unpacked3["AresiRCS"]
    t_vr = max(u3.vr.values())  # the independent `time`: the first value reference after every variable's
    assert [n for n, v in u3.vr.items() if v == t_vr] == ["time"]
    out = u3.vr["T_rcs"]
    run = run_host(host3, [*lifecycle3(0, u3, "rcs"), f"getr 0 {t_vr}", "step 0 0 0.01", f"getr 0 {t_vr}",
                           "getstate 0 0", "step 0 0.01 0.01", f"getr 0 {t_vr}", "setstate 0 0", f"getr 0 {t_vr}",
                           f"getr 0 {out}", "serialize 0 0", "setstate 0 0", f"getr 0 {t_vr}", "step 0 0.01 0.01",
                           f"getr 0 {t_vr}", f"setr 0 {t_vr} 5", "free 0"], tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    gets = [ln.split()[2:] for ln in run.lines if ln.startswith("getr 0 ")]
    times = [float(v) for st, v in gets if st == "0"]
    # 0 at the start, 0.01 after a step, 0.02 after the next, 0.01 again once the state of 0.01 s is set
    assert times[:4] == [0.0, 0.01, 0.02, 0.01]
    # a deserialized state's time is not known: refused, not guessed, until the next step
    assert gets[5][0] == "3" and run.logs(r"the time of the FMU state set last is not known")
    assert times[-1] == 0.02
    steps = [ln.split() for ln in run.lines if ln.startswith("step ")]
    assert [s[2:7] for s in steps[:2]] == [["0", "0", "0", "0", "0.01"], ["0", "0", "0", "0", "0.02"]]
    assert run.calls("getstate") == ["0"] and run.calls("setstate") == ["0", "0"]
    assert [ln.split()[2] for ln in run.lines if ln.startswith("serialize")] == ["0"]
    assert run.calls("setr") == ["3"] and run.logs(r"LOG rcs 3 logStatusError fmi3SetFloat64: time is the independent "
                                                   r"variable")


MISUSE = {
    "an array read": (["enter 0 0", "exit 0", "getr2 0 3"], "fmi3GetFloat64: 2 values for 1 value references: this "
                                                           "FMU has no arrays"),
    "a type it has none of": (["enter 0 0", "exit 0", "getu8 0 3"], "fmi3GetUInt8: no UInt8 variable has the value "
                                                                     "reference 3"),
    "NULL out-arguments": (["enter 0 0", "exit 0", "stepnull 0 0 0.01"], "fmi3DoStep: an out-argument is NULL"),
    "a negative step": (["enter 0 0", "exit 0", "step 0 0 -0.01"], "fmi3DoStep: currentCommunicationPoint 0 s, "
                                                                    "communicationStepSize -0.01 s"),
    "a second enter": (["enter 0 0", "enter 0 0"], "fmi3EnterInitializationMode is not allowed in the state "
                                                   "'initialization mode' (FMI 3.0, the co-simulation state machine)"),
    "a relative resource path": (["instpath 0 rcs2 {guid} 0 resources/"], "fmi3InstantiateCoSimulation: the resource "
                                                                          "path resources/ is not absolute"),
}


@pytest.fixture(scope="module")
def misuse_runs(host3, unpacked3, tmp_path_factory):
    u3, _ = unpacked3["AresiRCS"]
    return run_cases(host3, [f"load 0 {u3.dir} {u3.id}"], {
        k: [f"inst 0 rcs {u3.guid} 0", *(ln.format(guid=u3.guid) for ln in script), "free 0"]
        for k, (script, _) in MISUSE.items()},
        tmp_path_factory.mktemp("misuse3"))


@pytest.mark.parametrize("case", MISUSE)
def test_what_fmi3_or_the_fmu_does_not_allow_is_refused_with_a_message(misuse_runs, case):
    run = misuse_runs[case]
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.logs("LOG rcs2? 3 logStatusError " + re.escape(MISUSE[case][1])), run.lines
    calls = [ln for ln in run.lines if not ln.startswith("LOG ")]
    assert calls[-1] == "free 0 ok" and calls[-2].split()[2] in ("3", "null"), run.lines


def test_no_message_to_an_fmi3_host_speaks_of_fmi2(misuse_runs, host3, unpacked3, tmp_path):
    """The loader's core checks FMI 2.0 calls; an FMI 3.0 host hears of the FMI 3.0 calls it made. Every
    message of this module's misuses, and of a batch across the API (the state machine, the value gate,
    FMU states, the token, a folder that is no FMU's), names no fmi2 call, no FMI 2.0, GUID or URI."""
    u3, _ = unpacked3["AresiRCS"]
    run = run_host(host3, [f"load 0 {u3.dir} {u3.id}", "inst 0 a {nope} 0", "instpath 0 a x 0 /tmp/",
                           f"inst 0 a {u3.guid} 0", "exit 0", "step 0 0 0.01", "getr 0 3", "setr 0 9999 1",
                           "seti 0 0 1", "enter 0 nan", "enter 0 0", "setr 0 3 1", "exit 0", "getstate 0 1",
                           "freestate 0 1", "setstate 0 1", "freestate 0 1", "serbuf 0 2 1", "debug 0 1 logBogus",
                           "term 0", "step 0 0 0.01", "free 0", "free 0", "getr 0 3"], tmp_path)
    assert run.returncode == 0 and run.lines[-1] == "END", run.stderr[-2000:]
    said = [ln for r in [run, *misuse_runs.values()] for ln in r.logs()]
    assert len(run.logs(" 3 ")) == 16, run.lines  # one message for each refused call
    for ln in said:
        assert not re.search(r"fmi2|FMI 2\.0|GUID|URI|file:", ln), ln
    for call in ("fmi3InstantiateCoSimulation", "fmi3ExitInitializationMode", "fmi3DoStep", "fmi3GetFloat64",
                 "fmi3SetFloat64", "fmi3SetInt32", "fmi3EnterInitializationMode", "fmi3SetFMUState",
                 "fmi3FreeFMUState", "fmi3SerializeFMUState", "fmi3SetDebugLogging", "fmi3FreeInstance"):
        assert any(call in ln for ln in run.logs(" 3 ")), (call, run.lines)


def test_a_second_free_event_mode_and_a_wrong_token_are_refused_and_the_host_exits_0(host3, unpacked3, tmp_path):
    u3, _ = unpacked3["AresiRCS"]
    run = run_host(host3, [*lifecycle3(0, u3, "rcs"), "free 0", "free 0", "step 0 0 0.01",
                           f"load 1 {u3.dir} {u3.id}", f"instevent 1 rcs2 {u3.guid}", "inst 1 rcs3 {nope} 0"],
                   tmp_path)
    assert run.returncode == 0 and run.lines[-1] == "END", run.stderr[-2000:]
    assert run.calls("step")[0] == "3" and run.logs(r"was freed by fmi3FreeInstance")
    assert run.calls("instevent") == ["null"] and run.logs(r"this FMU has no event mode")
    assert run.calls("inst")[-1] == "null" and run.logs(r"does not match this FMU's")


@pytest.mark.slow  # 20 s of the whole system in each C host
def test_the_fmi3_system_fmu_in_the_c_host_gives_the_fmi2_system_fmus_numbers(host, host3, fmu_dir, tmp_path):
    """fmi3/AresISystem.fmu (the FMU container behind the loader's FMI 3.0 layer) stepped by the FMI 3.0
    host, against AresISystem.fmu stepped by the FMI 2.0 host: the same numbers, to the last digit."""
    from .c_host import blas_env
    u3 = unpack(fmu_dir / "fmi3" / "AresISystem.fmu", tmp_path / "s3")
    u2 = unpack(fmu_dir / "AresISystem.fmu", tmp_path / "s2")
    names = ["vehicle.altitude", "vehicle.mach", "vehicle.q1", "controller.delta_y_cmd", "rcs.T_rcs"]
    vrs = " ".join(str(u2.vr[n]) for n in names)
    assert [u3.vr[n] for n in names] == [u2.vr[n] for n in names]
    run3 = run_host(host3, [*lifecycle3(0, u3, "sys"), f"run 0 0 {H} 2000 {tmp_path / 'three.csv'} {vrs}", "term 0",
                            "free 0"], tmp_path, env=blas_env(), timeout=600)
    run2 = run_host(host, [f"load 0 {u2.dir} {u2.id}", f"inst 0 sys {u2.guid} 0", "setup 0 0", "enter 0", "exit 0",
                           f"run 0 0 {H} 2000 {tmp_path / 'two.csv'} {vrs}", "term 0", "free 0"], tmp_path,
                    env=blas_env(), timeout=600)
    for run in (run3, run2):
        assert run.returncode == 0 and run.calls("run") == ["0"], (run.lines[-5:], run.stderr[-2000:])
    three = (tmp_path / "three.csv").read_bytes()
    assert three == (tmp_path / "two.csv").read_bytes()
    assert float(three.splitlines()[-1].split(b",")[1]) > 3000.0  # it flew: altitude at 20 s
