"""The bad-input matrix, a hostile C host: resource locations of every legal and illegal form, instance
names that are printf formats, FMU-state bytes that were altered, forged or belong to another FMU, and
stale state handles. The C hosts (tests/fmus/hosts) have no Python in them and run with an empty
environment (no locale: LC_CTYPE is "C"); every case runs in both (any_host: the FMI 2.0 FMUs in the
FMI 2.0 host, their FMI 3.0 twins in the FMI 3.0 host), the resource locations each in its own
version's forms (URIs in FMI 2.0, paths in FMI 3.0). The cases of one kind run one after the other
in one host process (run_cases), each in an instance of its own: every case must leave the process
alive to its exit status 0, and a refusal is an error status (or NULL) and one message, never a
crash."""

from __future__ import annotations

import re
import struct
import urllib.parse
import zlib

import pytest

from tests.fmus.c_host import run_cases, run_host, unpack

HEADER = 160


@pytest.fixture(scope="module")
def odd(fmu_dir, tmp_path_factory):
    """The RCS FMU unpacked under a folder whose name holds non-ASCII, '%' and '#'."""
    return unpack(fmu_dir / "AresiRCS.fmu", tmp_path_factory.mktemp("hostile") / "é-ü%#x" / "rcs")


@pytest.fixture(scope="module")
def any_odd(any_host, fmu_dir, tmp_path_factory):
    """The same, of any_host's version."""
    return unpack(any_host.fmu(fmu_dir, "AresiRCS"), tmp_path_factory.mktemp("hostile") / "é-ü%#x" / "rcs")


@pytest.fixture(scope="module")
def any_two(any_host, fmu_dir, tmp_path_factory):
    root = tmp_path_factory.mktemp("two")
    return {n: unpack(any_host.fmu(fmu_dir, n), root / n) for n in ("AresiRCS", "AresiController")}


def quoted(u) -> str:
    return urllib.parse.quote(f"{u.dir}/resources")


LEGAL = {
    "file-triple-slash-escaped": lambda u: "file://" + quoted(u),
    "file-single-slash": lambda u: "file:" + quoted(u),
    "file-localhost": lambda u: "file://localhost" + quoted(u),
    "scheme-and-host-in-capitals": lambda u: "FILE://LOCALHOST" + quoted(u),
    "raw-utf8-and-percent": lambda u: f"file://{u.dir}/resources",
    "every-byte-but-slash-escaped": lambda u: "file://" + "".join(
        "/" if b == 0x2F else f"%{b:02X}" for b in f"{u.dir}/resources".encode()),
    "trailing-slash": lambda u: "file://" + quoted(u) + "/",
}


@pytest.fixture(scope="module")
def legal_runs(host, odd, tmp_path_factory):
    return run_cases(host, [f"load 0 {odd.dir} {odd.id}"], {
        form: [f"insturi 0 x {odd.guid} 0 {make(odd)}", "setup 0 0", "enter 0", "exit 0", "step 0 0 0.01",
               f"getr 0 {odd.vr['T_rcs']}", "free 0"] for form, make in LEGAL.items()},
        tmp_path_factory.mktemp("legal"))


@pytest.mark.parametrize("form", LEGAL, ids=list(LEGAL))
def test_every_legal_resource_location_runs(form, legal_runs):
    run = legal_runs[form]
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("insturi") == ["ok"], run.lines
    assert run.calls("step") == ["0"] and run.calls("getr") == ["0"], run.lines
    assert not run.logs(r"^LOG x [34] "), run.lines


ILLEGAL = {
    "null": (lambda u: "NULL", r"the resource location is NULL"),
    "empty": (lambda u: "", r"not a file URI"),
    "http": (lambda u: "http://example.org/r", r"not a file URI"),
    "other-host": (lambda u: "file://elsewhere" + quoted(u), r"names a host other than this machine"),
    "relative": (lambda u: "file:resources", r"not an absolute path"),
    "escaped-nul": (lambda u: "file://" + quoted(u) + "%00x", r"escaped NUL byte"),
    "not-utf8": (lambda u: "file:///tmp/%E9t%E9", r"not UTF-8"),
    "literal-percent-20": (lambda u: "file:///tmp/a%2520b", r"%20, which the FMU's runtime .* reads as a space"),
    "no-such-folder": (lambda u: "file:///nonexistent/resources", r"is not this FMU's resources folder"),
    "folder-of-another-fmu": (lambda u: "file:///tmp", r"no aresi_loader.cfg in /tmp"),
    "windows-drive": (lambda u: "file:///C:/fmu/resources", r"is not this FMU's resources folder"),
}


@pytest.fixture(scope="module")
def illegal_runs(host, odd, tmp_path_factory):
    return run_cases(host, [f"load 0 {odd.dir} {odd.id}", f"load 1 {odd.dir} {odd.id}"], {
        form: [f"insturi 0 x {odd.guid} 0 {make(odd)}", f"inst 1 y {odd.guid} 0", "setup 1 0", "enter 1", "exit 1",
               "step 1 0 0.01", "free 1"] for form, (make, _) in ILLEGAL.items()},
        tmp_path_factory.mktemp("illegal"))


@pytest.mark.parametrize("form", ILLEGAL, ids=list(ILLEGAL))
def test_an_unusable_resource_location_is_null_after_one_message(form, illegal_runs):
    pattern = ILLEGAL[form][1]
    run = illegal_runs[form]
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("insturi") == ["null"], run.lines
    errors = run.logs(r"^LOG x 3 ")
    assert len(errors) == 1, run.lines
    assert re.search(pattern, errors[0]), errors[0]
    # the refusal broke nothing: a correct instantiation in the same process still runs
    assert run.calls("inst") == ["ok"] and run.calls("step") == ["0"], run.lines


# FMI 3.0 gives the resources as a path (with a trailing separator); the loader's core reads a URI,
# which the FMI 3.0 layer makes of it, escaping every byte a URI may not hold as it is
LEGAL3 = {
    "trailing-slash": lambda u: f"{u.dir}/resources/",
    "no-trailing-slash": lambda u: f"{u.dir}/resources",
    "doubled-slashes": lambda u: f"{u.dir}//resources//",
    "a-dot-segment": lambda u: f"{u.dir}/./resources/",
}
ILLEGAL3 = {
    "null": (lambda u: "NULL", r"the resource path is NULL"),
    "empty": (lambda u: "", r"the resource path is empty"),
    "relative": (lambda u: "resources/", r"the resource path resources/ is not absolute"),
    "a-file-uri": (lambda u: f"file://{u.dir}/resources/", r"the resource path file:///.*/resources/ is not absolute"),
    "not-utf8": (lambda u: "/tmp/\udce9t\udce9/", r"not UTF-8"),
    "literal-percent-20": (lambda u: "/tmp/a%20b/", r"%20, which the FMU's runtime .* reads as a space"),
    "no-such-folder": (lambda u: "/nonexistent/resources/", r"the resource path /nonexistent/resources/ is not this "
                                                           r"FMU's resources folder"),
    "folder-of-another-fmu": (lambda u: "/tmp/", r"no aresi_loader.cfg in /tmp"),
}


@pytest.fixture(scope="module")
def odd3(fmu_dir, tmp_path_factory):
    """The FMI 3.0 RCS FMU unpacked under a folder whose name holds non-ASCII, '%' and '#'."""
    return unpack(fmu_dir / "fmi3" / "AresiRCS.fmu", tmp_path_factory.mktemp("hostile3") / "é-ü%#x" / "rcs")


@pytest.fixture(scope="module")
def path_runs(host3, odd3, tmp_path_factory):
    legal = {f"legal-{form}": [f"instpath 0 x {odd3.guid} 0 {make(odd3)}", "setup 0 0", "enter 0", "exit 0",
                               "step 0 0 0.01", f"getr 0 {odd3.vr['T_rcs']}", "free 0"] for form, make in LEGAL3.items()}
    illegal = {f"illegal-{form}": [f"instpath 0 x {odd3.guid} 0 {make(odd3)}", f"inst 1 y {odd3.guid} 0", "enter 1 0",
                                   "exit 1", "step 1 0 0.01", "free 1"] for form, (make, _) in ILLEGAL3.items()}
    return run_cases(host3, [f"load 0 {odd3.dir} {odd3.id}", f"load 1 {odd3.dir} {odd3.id}"], {**legal, **illegal},
                     tmp_path_factory.mktemp("paths"))


@pytest.mark.parametrize("form", LEGAL3, ids=list(LEGAL3))
def test_every_legal_fmi3_resource_path_runs(form, path_runs):
    run = path_runs[f"legal-{form}"]
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("instpath") == ["ok"], run.lines
    assert run.calls("step") == ["0"] and run.calls("getr") == ["0"], run.lines
    assert not run.logs(r"^LOG x [34] "), run.lines


@pytest.mark.parametrize("form", ILLEGAL3, ids=list(ILLEGAL3))
def test_an_unusable_fmi3_resource_path_is_null_after_one_message_in_a_paths_terms(form, path_runs):
    run = path_runs[f"illegal-{form}"]
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("instpath") == ["null"], run.lines
    errors = run.logs(r"^LOG x 3 ")
    assert len(errors) == 1, run.lines
    assert re.search(ILLEGAL3[form][1], errors[0]), errors[0]
    assert "URI" not in errors[0], errors[0]  # the host gave a path: the advice is a path's
    assert run.calls("inst") == ["ok"] and run.calls("step") == ["0"], run.lines


NAMES = ["a%n%s%s%s%n", "%x%x%x%x%x%x%x%x", "%999999999d", "%s", "name with spaces%"]


@pytest.fixture(scope="module")
def name_runs(any_host, any_odd, tmp_path_factory):
    return run_cases(any_host, [f"load 0 {any_odd.dir} {any_odd.id}"], {
        k: [f"inst 0 {name.replace(' ', '_')} {any_odd.guid} 1", "setup 0 0", "enter 0", "exit 0",
            f"setr 0 {any_odd.vr['T_rcs_cmd']} nan", "step 0 0 0.01", "free 0"] for k, name in enumerate(NAMES)},
        tmp_path_factory.mktemp("names"))


@pytest.mark.parametrize("name", NAMES)
def test_an_instance_name_is_text_never_a_format(name, name_runs):
    """The name reaches every message the FMU writes (debug logging on, and an error provoked): each
    arrives with the name as it was, and the host lives."""
    word = name.replace(" ", "_")
    run = name_runs[NAMES.index(name)]
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("inst") == ["ok"] and run.calls("step") == ["0"], run.lines
    logs = run.logs()
    assert any(f"{word}: initialized at t = 0 s" in ln for ln in logs), logs
    assert any(f"{word}.T_rcs_cmd = nan" in ln for ln in logs), logs


# Bytes a host may hand in as a name that are no UTF-8: Latin-1, a BOM-like pair, an overlong '/',
# an encoded surrogate. Written as surrogate escapes: run_host writes them as the raw bytes.
NOT_UTF8 = {"latin1": "caf\udce9", "ff-fe": "\udcff\udcfe", "overlong-slash": "x\udcc0\udcaf",
            "surrogate": "x\udced\udca0\udc80", "cut-short": "ab\udce2\udc82"}
ROLES = ["AresiVehicle", "AresiGuidance", "AresiController", "AresiRCS", "AresiFlex"]


def refuse_then_run(any_host, u, bad, tmp_path):
    run = run_host(any_host, [f"load 0 {u.dir} {u.id}", *(f"inst 0 {name} {u.guid} 1" for name in bad),
                          f"inst 0 good {u.guid} 0", "setup 0 0", "enter 0", "exit 0", "step 0 0 0.01", "free 0"],
                   tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("inst") == ["null"] * len(bad) + ["ok"], run.lines
    assert run.calls("step") == ["0"], run.lines
    errors = run.logs(r" 3 ")
    assert len(errors) == len(bad), run.lines
    for e in errors:
        assert re.search(r"the instance name '.*\\x[0-9a-f]{2}.*' is not UTF-8", e), e
        # the bytes are shown escaped, not passed on (the FMI 3.0 host prints its own copy of the name: FMI
        # 3.0's logMessage passes none)
        shown = e if any_host.fmi == 2 else e.split(" logStatusError ", 1)[1]
        assert shown.isascii(), ascii(e)
    return errors


@pytest.mark.parametrize("role", ROLES)
def test_a_name_that_is_not_utf8_is_null_after_one_message_on_every_role(role, any_host, any_roles, tmp_path):
    """pythonfmu makes a Python str of the name and crashed on these bytes; the loader refuses them
    first, fast path or not, and the process goes on to run a good instance."""
    errors = refuse_then_run(any_host, any_roles[role], list(NOT_UTF8.values()), tmp_path)
    assert any("caf\\xe9" in e for e in errors), errors


@pytest.mark.slow
def test_the_system_fmu_refuses_a_name_that_is_not_utf8(any_host, fmu_dir, tmp_path):
    u = unpack(any_host.fmu(fmu_dir, "AresISystem"), tmp_path / "sys")
    refuse_then_run(any_host, u, [NOT_UTF8["latin1"], NOT_UTF8["ff-fe"]], tmp_path)


def test_names_categories_and_guids_of_any_bytes_are_shown_escaped(any_host, any_roles, tmp_path):
    u = any_roles["AresiRCS"]
    run = run_host(any_host, [f"load 0 {u.dir} {u.id}", f"inst 0 x {u.guid[:-1]}\udce9 0", f"load 1 {u.dir} {u.id}",
                          f"inst 1 y {u.guid} 0",
                          "debug 1 1 log\udcff", "debug 1 1 logAll", "setup 1 0", "enter 1", "exit 1",
                          "step 1 0 0.01", "free 1"], tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("inst") == ["null", "ok"] and run.calls("debug") == ["3", "0"], run.lines
    assert run.calls("step") == ["0"], run.lines
    errors = run.logs(r" 3 ")
    assert len(errors) == 2 and all(e.isascii() for e in errors), errors
    assert "\\xe9 does not match" in errors[0] and "'log\\xff'" in errors[1], errors


STRINGS = ["NULL", "caf\udce9", "plain"]


@pytest.fixture(scope="module")
def string_runs(any_host, any_roles, tmp_path_factory):
    u = any_roles["AresiGuidance"]
    return run_cases(any_host, [f"load 0 {u.dir} {u.id}"], {
        k: [f"inst 0 g {u.guid} 0", "setup 0 0", "enter 0", "exit 0", f"sets 0 0 {text}", "step 0 0 0.01", "free 0"]
        for k, text in enumerate(STRINGS)}, tmp_path_factory.mktemp("strings"))


@pytest.mark.parametrize("text", STRINGS)
def test_a_string_set_is_refused_with_the_variable_named(text, string_runs):
    """Our FMUs declare no String variable: any fmi2SetString is an error naming the reference, and a
    NULL or non-UTF-8 text is never read as a Python str."""
    run = string_runs[STRINGS.index(text)]
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("sets") == ["3"] and run.calls("step") == ["0"], run.lines
    assert len(run.logs(r" 3 ")) == 1, run.lines


# ---- FMU states -------------------------------------------------------------------------------

def state_script(u, *tail):
    return [f"load 0 {u.dir} {u.id}", f"inst 0 a {u.guid} 0", "setup 0 0", "enter 0", "exit 0",
            f"setr 0 {u.vr['T_rcs_cmd']} 1234", "step 0 0 0.01", "getstate 0 1", *tail]


def saved_state(any_host, u, tmp_path):
    out = tmp_path / "state.bin"
    run = run_host(any_host, state_script(u, f"save 0 1 {out}", "free 0"), tmp_path)
    assert run.returncode == 0 and run.calls("save") == ["0"], (run.lines, run.stderr[-2000:])
    return out.read_bytes()


@pytest.fixture(scope="module")
def rcs_state(any_host, any_two, tmp_path_factory) -> bytes:
    """The RCS's state after one step, as the loader serializes it: taken once for the cases that
    alter it (each restores its own altered copy in a process of its own)."""
    return saved_state(any_host, any_two["AresiRCS"], tmp_path_factory.mktemp("rcs-state"))


def with_crc(data: bytes) -> bytes:
    """The loader's CRC-32 recomputed over altered bytes, as a forger would."""
    body = bytearray(data)
    body[28:32] = b"\0\0\0\0"
    body[28:32] = struct.pack("<I", zlib.crc32(bytes(body)) & 0xFFFFFFFF)
    return bytes(body)


def restore_script(u, f, *tail):
    return state_script(u, f"restore 0 2 {f}", *tail, f"getr 0 {u.vr['T_rcs']}", "step 0 0.01 0.01", "free 0")


def restore(any_host, u, tmp_path, data: bytes, *tail):
    f = tmp_path / "bad.bin"
    f.write_bytes(data)
    return run_host(any_host, restore_script(u, f, *tail), tmp_path)


def test_a_serialized_state_restores_in_a_new_process_and_instance(any_host, any_two, tmp_path):
    u = any_two["AresiRCS"]
    data = saved_state(any_host, u, tmp_path)
    assert data[:8] == b"ARESIST2" and b"pickle" not in data and data[HEADER:HEADER + 12] == b"aresi-state\n"
    f = tmp_path / "s.bin"
    f.write_bytes(data)
    run = run_host(any_host, [f"load 0 {u.dir} {u.id}", f"inst 0 other {u.guid} 0", "setup 0 0", "enter 0", "exit 0",
                          f"restore 0 2 {f}", "setstate 0 2", f"getr 0 {u.vr['T_rcs_cmd']}", "step 0 0.01 0.01",
                          "free 0"], tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("restore") == ["0"] and run.calls("setstate") == ["0"] and run.calls("step") == ["0"], run.lines
    assert [ln.split()[3] for ln in run.lines if ln.startswith("getr")] == ["1234"]


PICKLE = b"\x80\x04cos\nsystem\n(S'touch PWNED'\ntR."  # pickle's way to run os.system("touch PWNED")

FORGED = {
    # a pickle after the old 8-byte tag: the bytes that once ran os.system in the host
    "pickle-after-old-tag": (lambda d: b"ARS1\x04\x00\x00\x00" + PICKLE,
                             r"not a state serialized by an Ares-I FMU"),
    "pickle-as-payload": (lambda d: with_crc(d[:16] + struct.pack("<Q", HEADER + len(PICKLE)) + d[24:HEADER] + PICKLE),
                          None),
    "one-bit-flipped": (lambda d: d[:HEADER + 20] + bytes([d[HEADER + 20] ^ 1]) + d[HEADER + 21:], r"altered \(CRC-32"),
    "state-word-patched": (lambda d: d[:24] + struct.pack("<I", 1) + d[28:], r"altered \(CRC-32"),
    "state-word-forged": (lambda d: with_crc(d[:24] + struct.pack("<I", 3) + d[28:]), r"FMI state word is not"),
    "cut-short": (lambda d: d[:-5], r"shorter than the state"),
    "nine-bytes": (lambda d: d[:9], r"not a state serialized"),
    "empty": (lambda d: b"", r"not a state serialized"),
    "other-guid": (lambda d: with_crc(d[:32] + b"{00000000-0000-0000-0000-000000000000}".ljust(64, b"\0") + d[96:]),
                   r"another FMU or build"),
    "other-version": (lambda d: with_crc(d[:8] + struct.pack("<I", 3) + d[12:]), r"format version"),
}


@pytest.fixture(scope="module")
def forged_runs(any_host, any_two, rcs_state, tmp_path_factory):
    """Each forged case restored into an instance of its own, all in one host process run in `tmp`."""
    u, tmp = any_two["AresiRCS"], tmp_path_factory.mktemp("forged")
    cases = {}
    for case, (make, _) in FORGED.items():
        f = tmp / f"{case}.bin"
        f.write_bytes(make(rcs_state))
        cases[case] = restore_script(u, f)[1:]  # the FMU is loaded once, by the head
    return tmp, run_cases(any_host, restore_script(u, "-")[:1], cases, tmp)


@pytest.mark.parametrize("case", FORGED, ids=list(FORGED))
def test_forged_or_damaged_state_bytes_are_refused_and_run_nothing(case, forged_runs):
    pattern = FORGED[case][1]
    tmp, runs = forged_runs
    run = runs[case]
    assert run.returncode == 0, run.stderr[-2000:]
    assert not (tmp / "PWNED").exists() and not list(tmp.glob("**/PWNED"))
    if pattern is None:  # past the loader's checks (a forger recomputed the CRC): the model's reader refuses it
        assert run.calls("restore") == ["3"], run.lines
        assert run.logs(r"not a serialized Ares-I FMU state"), run.lines
        assert run.calls("step")[-1] == "0", run.lines  # fmi2Error, not fmi2Fatal: the instance goes on
        return
    assert run.calls("restore") == ["3"], run.lines
    errors = run.logs(r"^LOG a 3 ")
    assert len(errors) == 1, run.lines
    assert re.search(pattern, errors[0]), errors[0]
    assert run.calls("step")[-1] == "0", run.lines  # the instance goes on


def test_a_state_of_another_fmu_is_refused(any_host, any_two, tmp_path):
    ctrl = any_two["AresiController"]
    run = run_host(any_host, [f"load 0 {ctrl.dir} {ctrl.id}", f"inst 0 c {ctrl.guid} 0", "setup 0 0", "enter 0",
                          "exit 0", "getstate 0 1", f"save 0 1 {tmp_path / 'c.bin'}", "free 0"], tmp_path)
    assert run.calls("save") == ["0"], run.lines
    run = restore(any_host, any_two["AresiRCS"], tmp_path, (tmp_path / "c.bin").read_bytes())
    assert run.returncode == 0 and run.calls("restore") == ["3"], (run.lines, run.stderr[-1500:])
    assert any("another FMU or build" in ln for ln in run.logs(r"^LOG a 3 ")), run.lines
    assert run.calls("step")[-1] == "0"


def test_a_buffer_smaller_than_the_state_is_refused_and_not_overrun(any_host, any_two, tmp_path):
    u = any_two["AresiRCS"]
    size = len(saved_state(any_host, u, tmp_path))
    run = run_host(any_host, state_script(u, "serbuf 0 1 9", f"serbuf 0 1 {size - 1}", f"serbuf 0 1 {size}", "free 0"),
                   tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    got = [ln.split()[2:] for ln in run.lines if ln.startswith("serbuf")]
    assert got == [["3", "intact"], ["3", "intact"], ["0", "intact"]], run.lines


def test_a_freed_state_is_refused_even_when_its_memory_is_reused(any_host, any_two, tmp_path):
    """Take state 1, free it (the host keeps the stale handle), take state 2, which malloc may put at
    the same address, then restore the stale handle: refused, not state 2 restored in its place."""
    u = any_two["AresiRCS"]
    script = [f"load 0 {u.dir} {u.id}", f"inst 0 a {u.guid} 0", "setup 0 0", "enter 0", "exit 0",
              "getstate 0 1", "freestate 0 1", "getstate 0 2", "setstate 0 1", "setstate 0 2", "free 0"]
    run = run_host(any_host, script, tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("setstate") == ["3", "0"], run.lines
    assert run.logs(r"is not a live FMU state of the instance 'a'")


def test_a_config_without_a_guid_refuses_to_instantiate(any_host, fmu_dir, tmp_path):
    u = unpack(any_host.fmu(fmu_dir, "AresiRCS"), tmp_path / "rcs")
    cfg = u.dir / "resources" / "aresi_loader.cfg"
    cfg.write_text("".join(ln for ln in cfg.read_text().splitlines(keepends=True) if not ln.startswith("guid=")))
    run = run_host(any_host, [f"load 0 {u.dir} {u.id}", "inst 0 x {00000000-0000-0000-0000-000000000000} 0"], tmp_path)
    assert run.returncode == 0 and run.calls("inst") == ["null"], run.lines
    assert run.logs(any_host.says(r"records no GUID")), run.lines



def test_a_record_of_another_loader_contract_refuses_to_instantiate(any_host, fmu_dir, tmp_path):
    """A record the build wrote for another contract than the loader reads (parts of two builds in one
    FMU) is one message naming both numbers, not a failure said to be Python's."""
    u = unpack(any_host.fmu(fmu_dir, "AresiRCS"), tmp_path / "rcs")
    cfg = u.dir / "resources" / "aresi_loader.cfg"
    assert "\ncontract=1\n" in cfg.read_text()
    cfg.write_text(cfg.read_text().replace("\ncontract=1\n", "\ncontract=2\n"))
    run = run_host(any_host, [f"load 0 {u.dir} {u.id}", f"inst 0 x {u.guid} 0"], tmp_path)
    assert run.returncode == 0 and run.calls("inst") == ["null"], run.lines
    said = run.logs(any_host.says(r"fmi2Instantiate"))
    assert len(said) == 1 and re.search(r"the FMU cannot start: .*aresi_loader.cfg was written for loader contract 2, "
                                        r"and this FMU's loader reads contract 1 \(the FMU holds parts of two "
                                        r"builds: rebuild it\)", said[0]), said


def test_a_model_object_of_another_loader_contract_is_kept_off_the_fast_path(any_host, fmu_dir, tmp_path):
    """The model's object says which contract it keeps; of another number than the loader's, every call
    goes through pythonfmu (which calls none of the contract's methods), and the instance runs."""
    u = unpack(any_host.fmu(fmu_dir, "AresiRCS"), tmp_path / "rcs")
    [mine] = (u.dir / "resources").glob("*/fmus/loader_contract.py")
    mine.write_text(mine.read_text().replace("LOADER_CONTRACT = 1", "LOADER_CONTRACT = 2"))
    script = [f"load 0 {u.dir} {u.id}", f"inst 0 x {u.guid} 1", "setup 0 0", "enter 0", "exit 0",
              "step 0 0 0.01", "free 0"]
    run = run_host(any_host, script, tmp_path, env={"ARESI_LOADER_FAST_PATH": "1"})
    assert run.returncode == 0 and run.calls("inst") == ["ok"] and run.calls("step") == ["0"], run.lines
    assert run.logs(r"every call of 'x' goes through pythonfmu \(the model's object speaks another loader "
                    r"contract \(rebuild the FMU\)\)"), run.logs()

@pytest.mark.slow
def test_a_run_through_the_fmus_with_tmpdir_under_an_odd_folder(fmu_dir, tmp_path):
    """fmpy unpacks the FMUs under TMPDIR and names their resources by a percent-escaped URI: a folder
    name with non-ASCII, '%', '#' and a space runs like any other."""
    import os
    import subprocess
    import sys

    odd = tmp_path / "t é%#x"
    odd.mkdir()
    env = {**os.environ, "TMPDIR": str(odd)}
    done = subprocess.run([sys.executable, "-m", "aresi_cosim", "run", "nominal", "--stop-time", "0.5", "--no-plots",
                           "--fmu-dir", str(fmu_dir), "--out", str(odd / "out")], capture_output=True, text=True,
                          env=env, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert (odd / "out" / "results.csv").read_text().count("\n") == 52  # the header and t = 0, 0.01, ..., 0.5 s


@pytest.mark.slow
@pytest.mark.parametrize("name", ["a%n%s%s%s", "%x%x%x%x"])
def test_the_system_fmu_takes_a_printf_name_as_text(name, any_host, fmu_dir, tmp_path):
    """AresISystem.fmu names its five inner instances after its own, and their messages travel
    through the container to the host."""
    u = unpack(any_host.fmu(fmu_dir, "AresISystem"), tmp_path / "sys")
    run = run_host(any_host, [f"load 0 {u.dir} {u.id}", f"inst 0 {name} {u.guid} 1", "setup 0 0", "enter 0", "exit 0",
                          "step 0 0 0.01", "free 0"], tmp_path)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.calls("inst") == ["ok"] and run.calls("step") == ["0"], run.lines[-10:]
    assert any(f"{name}.AresiRCS.fmu: initialized at t = 0 s" in ln for ln in run.logs()), run.logs()[:20]


def test_fmpy_takes_a_printf_instance_name_as_text(fmu_dir):
    from aresi_cosim.orchestrator.cosim.backends.fmu import FmuSlave
    s = FmuSlave(fmu_dir / "AresiRCS.fmu", "a%n%s%s%s")
    try:
        s.set(["T_rcs_cmd"], [100.0])
        s.initialize(0.0)
        s.step(0.0, 0.01)
        assert s.get(["T_rcs"]) == [100.0]
    finally:
        s.close()
