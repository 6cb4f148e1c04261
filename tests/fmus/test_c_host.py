"""Our FMUs in a host with no Python in it: a plain C program (tests/fmus/hosts/fmi2_host.c), started
with an empty environment (no LD_PRELOAD, PYTHONPATH, PYTHONHOME, not even PATH), as a C/C++ tool
would load them. The FMU's loader must find and start CPython itself, give the numbers fmpy gives,
refuse what FMI 2.0 does not allow without crashing, pass its errors to the host's logger, and let
the host exit with status 0. Every case but fmpy's numbers runs in both hosts (any_host): the FMI 2.0
FMUs in the FMI 2.0 host, their FMI 3.0 twins in the FMI 3.0 host, whose messages name the FMI 3.0
call."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aresi_cosim.fmus.loader import CONFIG_NAME
from aresi_cosim.orchestrator.aresi import fmu_specs

from .c_host import find_python, run_cases, run_host, unpack

NAMES = [spec.fmu_name for spec in fmu_specs()]
ROLE_FMUS = ["AresiVehicle", "AresiGuidance", "AresiController", "AresiRCS", "AresiFlex"]
STEPS, H = 100, 0.01


@pytest.fixture(scope="module")
def unpacked(fmu_dir, tmp_path_factory):
    root = tmp_path_factory.mktemp("unpacked")
    return {name: unpack(fmu_dir / f"{name}.fmu", root / name) for name in NAMES}


@pytest.fixture(scope="module")
def any_unpacked(any_host, fmu_dir, tmp_path_factory):
    root = tmp_path_factory.mktemp(f"unpacked{any_host.fmi}")
    return {name: unpack(any_host.fmu(fmu_dir, name), root / name) for name in NAMES}


def lifecycle(slot, u, name="inst", logging=0):
    return [f"load {slot} {u.dir} {u.id}", f"inst {slot} {name} {u.guid} {logging}", f"setup {slot} 0",
            f"enter {slot}", f"exit {slot}"]


@pytest.mark.parametrize("name", NAMES)
def test_each_fmu_runs_in_a_c_host_with_an_empty_environment_and_gives_fmpys_numbers(host, unpacked, fmu_dir,
                                                                                   tmp_path, name):
    """100 steps of 0.01 s from the start values; every Real output after each step equals what
    fmpy's own master reads from the same FMU, to the last bit (the same code on the same CPython)."""
    from fmpy import simulate_fmu

    u = unpacked[name]
    csv = tmp_path / "c.csv"
    vrs = " ".join(str(u.vr[n]) for n in u.outputs)
    run = run_host(host, [*lifecycle(0, u), f"run 0 0 {H} {STEPS} {csv} {vrs}", "term 0", "free 0"], tmp_path)
    assert run.returncode == 0, (run.lines[-5:], run.stderr[-2000:])
    assert run.calls("inst") == ["ok"] and run.calls("run") == ["0"] and run.calls("term") == ["0"]
    ours = np.loadtxt(csv, delimiter=",", ndmin=2)
    ref = simulate_fmu(str(fmu_dir / f"{name}.fmu"), start_time=0.0, stop_time=STEPS * H, step_size=H,
                       output_interval=H, output=u.outputs, fmi_type="CoSimulation")
    assert ours.shape == (STEPS, 1 + len(u.outputs))
    np.testing.assert_allclose(ours[:, 0], ref["time"][1:], rtol=0, atol=1e-12)
    for k, n in enumerate(u.outputs):
        np.testing.assert_array_equal(ours[:, 1 + k], ref[n][1:], err_msg=n)


def test_the_five_role_fmus_run_in_one_c_process_and_it_exits_0(any_host, any_unpacked, tmp_path):
    script = []
    for k, name in enumerate(ROLE_FMUS):
        script += lifecycle(k, any_unpacked[name], name=name.lower())
    for k, name in enumerate(ROLE_FMUS):
        u = any_unpacked[name]
        script.append(f"run {k} 0 {H} 20 {tmp_path / name}.csv {u.vr[u.outputs[0]]}")
    script += [f"free {k}" for k in range(len(ROLE_FMUS))]
    run = run_host(any_host, script, tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("inst") == ["ok"] * 5 and run.calls("run") == ["0"] * 5 and run.lines[-1] == "END"


def test_the_host_may_unload_and_load_the_fmu_again(any_host, any_unpacked, tmp_path):
    """dlclose of the FMU releases pythonfmu's library once (pythonfmu 0.7.0 would release its
    interpreter state twice); a new load starts afresh in the same interpreter."""
    u = any_unpacked["AresiRCS"]
    script = []
    for _ in range(3):
        script += [*lifecycle(0, u), "step 0 0 0.01", "term 0", "free 0", "unload 0"]
    run = run_host(any_host, script, tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("step") == ["0"] * 3 and run.calls("unload") == ["0"] * 3


# ---- misuse: each a subprocess that must get fmi2Error and a message, and exit 0 ----------------

def test_a_second_free_and_a_call_after_free_are_refused(any_host, any_unpacked, tmp_path):
    u = any_unpacked["AresiRCS"]
    run = run_host(any_host, [*lifecycle(0, u, "rcs"), "free 0", "free 0", "step 0 0 0.01", "getr 0 0"], tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("step") == ["3"] and run.calls("getr") == ["3"]
    assert len(run.logs(any_host.says(r"LOG rcs 3 logStatusError .*was freed by fmi2FreeInstance"))) == 3


def test_freed_and_foreign_fmu_states_are_refused(any_host, any_unpacked, tmp_path):
    u = any_unpacked["AresiController"]
    run = run_host(any_host, [*lifecycle(0, u, "a"), *lifecycle(1, u, "b"),
                          "getstate 0 0", "freestate 0 0", "setstate 0 0", "freestate 0 0",
                          "getstate 0 1", "setstate 1 1", "serialize 1 1",
                          "step 0 0 0.01", "setstate 0 1", "serialize 0 1", "setstate 0 1", "free 0", "free 1"],
                   tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    # a freed state twice, then a state of instance a given to b (set and serialize)
    assert run.calls("setstate") == ["3", "3", "0", "0"]
    assert run.calls("freestate") == ["0", "3"]
    assert [ln.split()[2] for ln in run.lines if ln.startswith("serialize")] == ["3", "0"]
    assert len(run.logs(r"is not a live FMU state of the instance 'a' \(freed")) == 2
    assert len(run.logs(r"LOG b 3 .*is not a live FMU state of the instance 'b'")) == 2


OUTSIDE = [
    (["step 0 0 0.01"], "fmi2DoStep is not allowed in the state 'instantiated'"),
    (["getr 0 0"], "fmi2GetReal is not allowed in the state 'instantiated'"),
    (["exit 0"], "fmi2ExitInitializationMode is not allowed in the state 'instantiated'"),
    (["term 0"], "fmi2Terminate is not allowed in the state 'instantiated'"),
    (["setup 0 0", "enter 0", "setup 0 0"], "fmi2SetupExperiment is not allowed in the state 'initialization mode'"),
    (["setup 0 0", "enter 0", "exit 0", "enter 0"], "fmi2EnterInitializationMode is not allowed in the state 'step complete'"),
    (["setup 0 0", "enter 0", "exit 0", "term 0", "step 0 0 0.01"], "fmi2DoStep is not allowed in the state 'terminated'"),
]
# FMI 3.0 has no fmi2SetupExperiment: its start time comes with fmi3EnterInitializationMode, which a
# second time is refused by the same rule
OUTSIDE3 = {4: ["setup 0 0", "enter 0", "enter 0"]}


@pytest.fixture(scope="module")
def outside_runs(any_host, any_unpacked, tmp_path_factory):
    """Each case on an instance of its own, all in one host process."""
    u = any_unpacked["AresiGuidance"]
    return run_cases(any_host, [f"load 0 {u.dir} {u.id}"], {
        k: [f"inst 0 g {u.guid} 0", *(OUTSIDE3.get(k, script) if any_host.fmi == 3 else script), "free 0"]
        for k, (script, _) in enumerate(OUTSIDE)},
        tmp_path_factory.mktemp("outside"))


@pytest.mark.parametrize("k", range(len(OUTSIDE)), ids=[refused for _, refused in OUTSIDE])
def test_calls_outside_the_fmi_state_machine_are_refused(k, any_host, outside_runs):
    refused = any_host.says(OUTSIDE[k][1])
    run = outside_runs[k]
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.logs("LOG g 3 logStatusError " + refused.replace("(", r"\(")), run.lines
    calls = [ln for ln in run.lines if not ln.startswith("LOG ")]
    assert calls[-1] == "free 0 ok" and calls[-2].split()[2] == "3", run.lines  # the last call before the free


def test_reset_returns_to_instantiated_and_the_instance_runs_again(any_host, any_unpacked, tmp_path):
    u = any_unpacked["AresiFlex"]
    run = run_host(any_host, [*lifecycle(0, u), "step 0 0 0.01", "reset 0", "step 0 0 0.01", "setup 0 0", "enter 0",
                          "exit 0", "step 0 0 0.01", "free 0"], tmp_path)
    assert run.returncode == 0
    assert run.calls("step") == ["0", "3", "0"] and run.calls("reset") == ["0"]


def test_twenty_instantiate_refused_initialization_free_cycles_then_a_good_run_and_exit_0(any_host, any_unpacked, tmp_path):
    """An initial position at the Earth's centre (each coordinate within its declaration, the whole
    not) makes the model refuse fmi2ExitInitializationMode: fmi2Error, not fmi2Fatal (the instance
    could be reset). With logging off (fmpy's default) the host still sees why, under FMI's status
    categories."""
    u = any_unpacked["AresiVehicle"]
    script = [f"load 0 {u.dir} {u.id}"]
    for k in range(20):
        script += [f"inst 0 v{k} {u.guid} 0", *(f"setr 0 {u.vr[f'r0_eci_{a}']} 0" for a in "xyz"), "setup 0 0",
                   "enter 0", "exit 0", "step 0 0 0.01", "free 0"]
    script += lifecycle(0, u, "good")[1:] + ["step 0 0 0.01", "free 0"]
    run = run_host(any_host, script, tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("exit") == ["3"] * 20 + ["0"] and run.calls("step") == ["3"] * 20 + ["0"]
    assert len(run.logs(r"3 logStatusError v\d+: vehicle: initial position \|r0\| = 0 ft is inside the Earth")) == 20
    assert not run.logs(r" 4 logStatusFatal ")
    assert not run.logs("(null)")  # every message has a category


def test_debug_messages_follow_set_debug_logging_and_unknown_categories_are_refused(any_host, any_unpacked, fmu_dir,
                                                                                    tmp_path):
    """Each FMU logs 'initialized at t = 0 s' (status OK, category logAll) at the end of its
    initialization: the host sees it only with debug logging on for logAll."""
    u = any_unpacked["AresiRCS"]
    init = r"LOG r 0 logAll r: initialized at t = 0 s"
    quiet = run_host(any_host, [*lifecycle(0, u, "r", logging=0), "free 0"], tmp_path)
    loud = run_host(any_host, [*lifecycle(0, u, "r", logging=1), "free 0"], tmp_path)
    assert not quiet.logs(init) and len(loud.logs(init)) == 1
    run = run_host(any_host, [f"load 0 {u.dir} {u.id}", f"inst 0 r {u.guid} 1", "debug 0 1 logBogus",
                          "debug 0 1 logStatusError", "setup 0 0", "enter 0", "exit 0", "reset 0",
                          "debug 0 1 logAll", "setup 0 0", "enter 0", "exit 0", "reset 0", "debug 0 0",
                          "setup 0 0", "enter 0", "exit 0", "free 0"], tmp_path)
    assert run.calls("debug") == ["3", "0", "0", "0"]
    assert run.logs("unknown log category 'logBogus'; this FMU has logStatusWarning; logStatusDiscard; "
                    "logStatusError; logStatusFatal; logAll")
    assert len(run.logs(init)) == 1  # only the initialization with logAll on


def test_a_wrong_guid_is_refused_at_instantiation(any_host, any_unpacked, tmp_path):
    u = any_unpacked["AresiRCS"]
    run = run_host(any_host, [f"load 0 {u.dir} {u.id}", "inst 0 r {00000000-0000-0000-0000-000000000000} 0"], tmp_path)
    assert run.returncode == 0 and run.calls("inst") == ["null"]
    assert run.logs(any_host.says("GUID {00000000-0000-0000-0000-000000000000} does not match this FMU's ") + u.guid)


# ---- finding Python -------------------------------------------------------------------------------

def moved_interpreter(u, dest):
    """A copy of the any_unpacked FMU whose recorded interpreter is gone, as on another machine."""
    shutil.copytree(u.dir, dest)
    cfg = dest / "resources" / CONFIG_NAME
    text = cfg.read_text()
    cfg.write_text("\n".join(ln if not ln.startswith(("python_executable=", "python_library="))
                             else ln.split("=")[0] + "=/nonexistent/bin/python3" for ln in text.splitlines()) + "\n")
    return type(u)(dest, u.id, u.guid, u.vr, u.outputs)


def test_with_no_usable_python_instantiate_returns_null_and_says_what_to_set(any_host, any_unpacked, tmp_path):
    u = moved_interpreter(any_unpacked["AresiRCS"], tmp_path / "fmu")
    run = run_host(any_host, [f"load 0 {u.dir} {u.id}", f"inst 0 r {u.guid} 0", f"inst 0 r {u.guid} 0"], tmp_path,
                   env={"PATH": str(tmp_path)})
    assert run.returncode == 0 and run.calls("inst") == ["null", "null"]
    (message,) = set(run.logs("LOG r 3 logStatusError"))
    assert "ARESI_PYTHON (not set)" in message and "/nonexistent/bin/python3 (not found)" in message
    assert "set ARESI_PYTHON to a Python 3.11 or newer executable that has numpy and scipy" in message
    if Path("/usr/bin/python3").exists():
        assert "/usr/bin/python3 (" in message  # the documented fallback was tried


def test_on_another_machine_aresi_python_is_the_one_step(any_host, any_unpacked, tmp_path):
    """The recorded interpreter gone: ARESI_PYTHON naming an executable, or its libpython, suffices."""
    import sysconfig

    u = moved_interpreter(any_unpacked["AresiGuidance"], tmp_path / "fmu")
    script = [*lifecycle(0, u), "step 0 0 0.01", "free 0"]
    libdir = sysconfig.get_config_var("LIBDIR")
    lib = Path(libdir) / sysconfig.get_config_var("INSTSONAME")
    for value in (sys.executable, str(lib)):
        run = run_host(any_host, script, tmp_path, env={"ARESI_PYTHON": value})
        assert run.returncode == 0, run.stderr[-2000:]
        assert run.calls("inst") == ["ok"] and run.calls("step") == ["0"], (value, run.lines)


@pytest.mark.parametrize("version, reason", [("3.10", r"\(Python 3\.10\.\d+; 3\.11 or newer is needed\)"),
                                             ("3.12", r"\(Python 3\.12\.\d+ lacks numpy scipy\)"),
                                             ("3.13", r"\(Python 3\.13\.\d+ lacks numpy scipy\)")])
def test_aresi_python_naming_an_unusable_interpreter_says_why(any_host, any_unpacked, tmp_path, version, reason):
    exe = find_python(version)
    if exe is None:
        pytest.skip(f"no python{version} on this machine")
    has = subprocess.run([exe, "-c", "import numpy, scipy"], capture_output=True).returncode == 0
    if version != "3.10" and has:
        pytest.skip(f"python{version} here has numpy and scipy: nothing to refuse")
    u = any_unpacked["AresiRCS"]
    run = run_host(any_host, [f"load 0 {u.dir} {u.id}", f"inst 0 r {u.guid} 0"], tmp_path,
                   env={"ARESI_PYTHON": exe, "PATH": os.environ.get("PATH", "")})
    assert run.calls("inst") == ["null"] and run.logs(reason), run.lines
