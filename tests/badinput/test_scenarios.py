"""The bad-input matrix, scenario files: every key's type, every name, every value a scenario sets."""

from __future__ import annotations

import pytest

CASES = [
    # (id, TOML text, pattern); {f} is the file's name in the message
    ("malformed", "stop_time = [1,\n", r"{f}: malformed TOML"),
    ("binary", b"\xff\xfe\x00garbage\x80", r"{f}: malformed TOML"),
    ("unknown-key", 'stop_tme = 10\n', r"{f}: unknown key\(s\) \['stop_tme'\]"),
    ("stop-string", 'stop_time = "10"\n', r"{f}: stop_time: '10' is not a finite number"),
    ("stop-bool", 'stop_time = true\n', r"{f}: stop_time: True is not a finite number"),
    ("stop-nan", 'stop_time = nan\n', r"{f}: stop_time: nan is not a finite number"),
    ("step-zero", 'step = 0.0\n', r"{f}: step must be positive"),
    ("step-negative", 'step = -0.01\n', r"{f}: step must be positive"),
    ("step-string", 'step = "x"\n', r"{f}: step: 'x' is not a finite number"),
    ("parameters-not-table", 'parameters = 3\n', r"{f}: \[parameters\] must be a table"),
    ("parameters-unknown-role", '[parameters.engine]\nx = 1\n', r"{f}: \[parameters\.engine\]: unknown instance"),
    ("parameters-role-not-table", '[parameters]\nvehicle = 3\n', r"{f}: \[parameters\.vehicle\] must be a table"),
    ("parameter-string", '[parameters.vehicle]\nthrust_scale = "big"\n',
     r"{f}: parameters\.vehicle\.thrust_scale: 'big' is not a finite number"),
    ("parameter-array", '[parameters.vehicle]\nthrust_scale = [1]\n', r"parameters\.vehicle\.thrust_scale: \[1\]"),
    ("parameter-inf", '[parameters.vehicle]\nthrust_scale = inf\n', r"parameters\.vehicle\.thrust_scale: inf is not"),
    ("parameter-unknown", '[parameters.vehicle]\nthrust_scal = 1.0\n',
     r"{f}: parameters\.vehicle\.thrust_scal: vehicle has no variable 'thrust_scal' \(did you mean 'thrust_scale'"),
    ("parameter-below-min", '[parameters.vehicle]\nthrust_scale = -1.0\n',
     r"{f}: parameters\.vehicle\.thrust_scale: vehicle\.thrust_scale = -1\.0: below its declared minimum 0"),
    ("parameter-above-max", '[parameters.controller]\nmode = 7\n',
     r"parameters\.controller\.mode: controller\.mode = 7: above its declared maximum 3"),
    ("integer-given-a-fraction", '[parameters.controller]\nmode = 0.5\n',
     r"controller\.mode = 0\.5: an Integer takes a whole number"),
    ("integer-given-a-negative-fraction", '[parameters.vehicle]\ntvc_order = -0.5\n',
     r"vehicle\.tvc_order = -0\.5: an Integer takes a whole number"),
    ("integer-given-1e30", '[parameters.controller]\nmode = 1e30\n',
     r"controller\.mode = 1e\+30: outside the 32-bit range of an FMI Integer"),
    ("integer-given-a-bool", '[parameters.controller]\nmode = true\n', r"controller\.mode = True: an Integer does not "
     r"take a Boolean"),
    ("real-given-a-bool", '[parameters.vehicle]\nthrust_scale = true\n', r"vehicle\.thrust_scale = True: a Real does "
     r"not take a Boolean"),
    ("parameter-is-an-output", '[parameters.vehicle]\naltitude = 5.0\n',
     r"parameters\.vehicle\.altitude: vehicle\.altitude cannot be set: it is an output"),
    ("parameter-is-a-connected-input", '[parameters.vehicle]\ndelta_y_cmd = 0.1\n',
     r"vehicle\.delta_y_cmd cannot be set: it is a connected input"),
    ("held-not-table", 'held = 3\n', r"{f}: \[held\] must be a table"),
    ("held-no-dot", '[held]\nvehicle = 1.0\n', r"{f}: held 'vehicle': expected ROLE\.INPUT"),
    ("held-unknown-role", '[held]\n"engine.x" = 1.0\n', r"{f}: held 'engine\.x': expected ROLE\.INPUT"),
    ("held-unknown-name", '[held]\n"rcs.T_disturbanc" = 1.0\n',
     r"{f}: held\.rcs\.T_disturbanc: rcs has no variable 'T_disturbanc' \(did you mean 'T_disturbance'"),
    ("held-an-output", '[held]\n"rcs.T_rcs" = 1.0\n', r"held\.rcs\.T_rcs: rcs\.T_rcs cannot be set: it is an output"),
    ("held-a-parameter", '[held]\n"rcs.T_max" = 1.0\n', r"rcs\.T_max cannot be set: it is a parameter, not an input"),
    ("held-a-connected-input", '[held]\n"rcs.T_rcs_cmd" = 1.0\n', r"rcs\.T_rcs_cmd cannot be set: it is a connected"),
    ("held-string", '[held]\n"rcs.T_disturbance" = "x"\n', r"held\.rcs\.T_disturbance: 'x' is not a finite number"),
    ("held-nan", '[held]\n"rcs.T_disturbance" = nan\n', r"held\.rcs\.T_disturbance: nan is not a finite number"),
    ("events-not-array", 'events = 3\n', r"{f}: events must be an array of tables"),
    ("event-missing-value", '[[events]]\ntime = 0.5\nset = "rcs.T_max"\n', r"{f}: events\[0\]: expected time = T"),
    ("event-unknown-key", '[[events]]\ntime = 0.5\nset = "rcs.T_max"\nvalue = 1.0\nwhen = 2\n', r"events\[0\]: expected"),
    ("event-after-the-run", '[[events]]\ntime = 5.0\nset = "rcs.T_max"\nvalue = 1.0\n',
     r"events\[0\]: time 5 s is outside the run \(0 to 1 s\)"),
    ("event-before-the-run", '[[events]]\ntime = -1.0\nset = "rcs.T_max"\nvalue = 1.0\n', r"time -1 s is outside"),
    ("event-unknown-role", '[[events]]\ntime = 0.5\nset = "engine.x"\nvalue = 1.0\n', r"set 'engine\.x': expected"),
    ("event-unknown-variable", '[[events]]\ntime = 0.5\nset = "rcs.T_mx"\nvalue = 1.0\n',
     r"events\[0\] \(set rcs\.T_mx\): rcs has no variable 'T_mx' \(did you mean 'T_max'"),
    ("event-below-min", '[[events]]\ntime = 0.5\nset = "rcs.T_max"\nvalue = -5000.0\n',
     r"events\[0\] \(set rcs\.T_max\): rcs\.T_max = -5000\.0: below its declared minimum 0"),
    ("event-on-a-fixed-parameter", '[[events]]\ntime = 0.5\nset = "vehicle.thrust_scale"\nvalue = 0.5\n',
     r"vehicle\.thrust_scale cannot be set: it is a fixed parameter"),
    ("event-on-an-output", '[[events]]\ntime = 0.5\nset = "vehicle.mass"\nvalue = 0.5\n',
     r"vehicle\.mass cannot be set: it is an output"),
    ("event-on-a-connected-input", '[[events]]\ntime = 0.5\nset = "rcs.T_rcs_cmd"\nvalue = 0.5\n',
     r"rcs\.T_rcs_cmd cannot be set: it is a connected input"),
    ("event-value-string", '[[events]]\ntime = 0.5\nset = "rcs.T_max"\nvalue = "off"\n', r"events\[0\]\.value: 'off'"),
    ("rates-zero", '[rates]\nflex = 0\n', r"{f}: rates\.flex = 0: a whole number of base steps >= 1"),
    ("rates-fraction", '[rates]\nflex = 1.5\n', r"rates\.flex = 1\.5: a whole number"),
    ("rates-unknown-role", '[rates]\nengine = 2\n', r"\[rates\] 'engine': unknown role"),
    ("rates-not-dividing", '[rates]\nflex = 7\n', r"flex: rate 7 does not divide the 100 steps"),
    ("record-unknown-role", '[record]\nengine = ["x"]\n', r"record\.engine: expected a role"),
    ("record-not-a-list", '[record]\nvehicle = "altitude"\n', r"record\.vehicle: expected a role and a list"),
    ("record-unknown-variable", '[record]\nvehicle = ["altitud"]\n',
     r"{f}: record\.vehicle: vehicle has no variable 'altitud' \(did you mean 'altitude'"),
    ("components-unknown-role", '[components]\nengine = "AresiRCS"\n', r"\[components\] 'engine': unknown role"),
    ("components-not-a-string", '[components]\nrcs = 3\n', r"components\.rcs must be an FMU name or path"),
    ("components-unknown-name", '[components]\nrcs = "AresiRCSTurbo"\n', r"rcs: unknown component 'AresiRCSTurbo'"),
    ("components-missing-file", '[components]\nrcs = "/nonexistent/R.fmu"\n', r"R\.fmu"),
]


@pytest.mark.parametrize("case", CASES, ids=lambda c: c[0])
def test_a_bad_scenario_file_is_one_line_naming_the_file_and_key(case, refused, tmp_path):
    name, text, pattern = case
    path = tmp_path / f"{name}.toml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(("" if "stop_time" in text else "stop_time = 1.0\n") + text)
    refused(["run", str(path), "--backend", "inprocess", "--no-plots", "--out", "{out}"],
            pattern.replace("{f}", path.name.replace(".", r"\.")), "untouched")


def test_a_component_path_in_a_scenario_is_the_scenario_files_own(tmp_path, monkeypatch):
    """[components] rcs = "X.fmu" names the file beside the scenario, not one of that name in the
    folder the run is started from."""
    from aresi_cosim.orchestrator.aresi.system.scenarios import load_scenario
    (tmp_path / "cfg").mkdir()
    (tmp_path / "elsewhere").mkdir()
    sc_file = tmp_path / "cfg" / "mine.toml"
    sc_file.write_text('[components]\nrcs = "X.fmu"\ncontroller = "sub/Y.fmu"\n')
    monkeypatch.chdir(tmp_path / "elsewhere")
    sc = load_scenario(sc_file)
    assert sc.components == {"rcs": str(tmp_path / "cfg" / "X.fmu"), "controller": str(tmp_path / "cfg" / "sub" / "Y.fmu")}
