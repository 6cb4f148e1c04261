"""A compiled FMI 3.0 co-simulation FMU with inputs and outputs of the FMI 3.0 scalar types, built with
gcc in the tests (the FMI 3.0 headers ship in fmpy's c-code/): what the engine must carry unchanged
between FMI 3.0 FMUs, and across to FMI 2.0 ones.

`Typed3` counts its steps n (0 at the start, +1 per fmi3DoStep) and at every communication point
gives, from its inputs and parameters:

  f64_out = gain * f64_in + t        Float64 (m)         f32_out = 2 * f32_in       Float32
  i8_out  = i8_in + n                Int8                u16_out = u16_in + n       UInt16
  i32_out = i32_in + n               Int32               i64_out = i64_in + n       Int64
  u64_out = u64_in + n               UInt64              b_out   = b_in xor (n odd) Boolean
  s_out   = s_in + "/" + n           String              e_out   = (e_in - 1 + n) mod 3 + 1  Enumeration
  t_out   = t                        Float64 (s)

terminate_at >= 0: the step that passes that time completes, then asks to end the simulation
(terminateSimulation, its last successful time the step's end); discard_at >= 0: the step that would
pass it returns fmi3Discard with its last successful time the step's start. Every function of the
FMI 3.0 API is exported; those the FMU does not support return fmi3Error.
"""

from __future__ import annotations

import re
from pathlib import Path

import fmpy

from .c_fmu import pack

GUID = "{aresi-typed3-0001}"

# (name, value reference, FMI type, causality, variability, start, unit)
VARIABLES = [
    ("time", 0, "Float64", "independent", "continuous", None, "s"),
    ("f64_in", 1, "Float64", "input", "continuous", "1.5", "m"),
    ("f64_out", 2, "Float64", "output", "continuous", None, "m"),
    ("gain", 3, "Float64", "parameter", "fixed", "1", None),
    ("t_out", 4, "Float64", "output", "continuous", None, "s"),
    ("f32_in", 5, "Float32", "input", "continuous", "0.25", None),
    ("f32_out", 6, "Float32", "output", "continuous", None, None),
    ("i8_in", 7, "Int8", "input", "discrete", "-3", None),
    ("i8_out", 8, "Int8", "output", "discrete", None, None),
    ("u16_in", 9, "UInt16", "input", "discrete", "60000", None),
    ("u16_out", 10, "UInt16", "output", "discrete", None, None),
    ("i32_in", 11, "Int32", "input", "discrete", "7", None),
    ("i32_out", 12, "Int32", "output", "discrete", None, None),
    ("i64_in", 13, "Int64", "input", "discrete", "5000000000", None),
    ("i64_out", 14, "Int64", "output", "discrete", None, None),
    ("u64_in", 15, "UInt64", "input", "discrete", "18000000000000000000", None),
    ("u64_out", 16, "UInt64", "output", "discrete", None, None),
    ("b_in", 17, "Boolean", "input", "discrete", "false", None),
    ("b_out", 18, "Boolean", "output", "discrete", None, None),
    ("s_in", 19, "String", "input", "discrete", "x", None),
    ("s_out", 20, "String", "output", "discrete", None, None),
    ("e_in", 21, "Enumeration", "input", "discrete", "2", None),
    ("e_out", 22, "Enumeration", "output", "discrete", None, None),
    ("terminate_at", 23, "Float64", "parameter", "fixed", "-1", None),
    ("discard_at", 24, "Float64", "parameter", "fixed", "-1", None),
]
FEEDS = {"f64_out": ["f64_in"], "t_out": [], "f32_out": ["f32_in"], "i8_out": ["i8_in"], "u16_out": ["u16_in"],
         "i32_out": ["i32_in"], "i64_out": ["i64_in"], "u64_out": ["u64_in"], "b_out": ["b_in"], "s_out": ["s_in"],
         "e_out": ["e_in"]}
TYPES = {v[0]: v[2] for v in VARIABLES}
START = {v[0]: v[5] for v in VARIABLES if v[5] is not None}

C_BODY = r'''
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"

#define GUID "@GUID@"

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    char name[64];
    double t, f64_in, gain, terminate_at, discard_at;
    float f32_in;
    int8_t i8_in; uint16_t u16_in; int32_t i32_in; int64_t i64_in, e_in; uint64_t u64_in;
    bool b_in;
    char s_in[256], s_out[300];
    long n;
    int initialized;
} Inst;

static const char *const VERSION = "3.0";
const char *fmi3GetVersion(void) { return VERSION; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
        fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
        const fmi3ValueReference required[], size_t nRequired, fmi3InstanceEnvironment env,
        fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    if (!token || strcmp(token, GUID) != 0) {
        if (log) log(env, fmi3Error, "logStatusError", "Typed3: instantiation token does not match this binary's");
        return NULL;
    }
    Inst *m = (Inst *)calloc(1, sizeof(Inst));
    m->env = env; m->log = log;
    strncpy(m->name, name ? name : "", sizeof m->name - 1);
    m->f64_in = 1.5; m->gain = 1.0; m->terminate_at = -1.0; m->discard_at = -1.0; m->f32_in = 0.25f;
    m->i8_in = -3; m->u16_in = 60000; m->i32_in = 7; m->i64_in = 5000000000LL; m->u64_in = 18000000000000000000ULL;
    m->e_in = 2; strcpy(m->s_in, "x");
    return m;
}

void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) { return fmi3OK; }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDef, fmi3Float64 tol, fmi3Float64 t0,
                                       fmi3Boolean stopDef, fmi3Float64 tStop) {
    ((Inst *)c)->t = t0; return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { ((Inst *)c)->initialized = 1; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }

#define GETTER(T, FN, EXPR) \
fmi3Status FN(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, T v[], size_t nv) { \
    Inst *m = (Inst *)c; if (nv != nvr) return fmi3Error; \
    for (size_t i = 0; i < nvr; i++) { switch (vr[i]) { EXPR default: return fmi3Error; } } return fmi3OK; }

GETTER(fmi3Float64, fmi3GetFloat64,
    case 0: v[i] = m->t; break; case 1: v[i] = m->f64_in; break; case 2: v[i] = m->gain * m->f64_in + m->t; break;
    case 3: v[i] = m->gain; break; case 4: v[i] = m->t; break; case 23: v[i] = m->terminate_at; break;
    case 24: v[i] = m->discard_at; break;)
GETTER(fmi3Float32, fmi3GetFloat32, case 5: v[i] = m->f32_in; break; case 6: v[i] = 2.0f * m->f32_in; break;)
GETTER(fmi3Int8, fmi3GetInt8, case 7: v[i] = m->i8_in; break; case 8: v[i] = (int8_t)(m->i8_in + m->n); break;)
GETTER(fmi3UInt16, fmi3GetUInt16, case 9: v[i] = m->u16_in; break; case 10: v[i] = (uint16_t)(m->u16_in + m->n); break;)
GETTER(fmi3Int32, fmi3GetInt32, case 11: v[i] = m->i32_in; break; case 12: v[i] = (int32_t)(m->i32_in + m->n); break;)
GETTER(fmi3Int64, fmi3GetInt64,
    case 13: v[i] = m->i64_in; break; case 14: v[i] = m->i64_in + m->n; break;
    case 21: v[i] = m->e_in; break; case 22: v[i] = (m->e_in - 1 + m->n) % 3 + 1; break;)
GETTER(fmi3UInt64, fmi3GetUInt64, case 15: v[i] = m->u64_in; break; case 16: v[i] = m->u64_in + (uint64_t)m->n; break;)
GETTER(fmi3Boolean, fmi3GetBoolean, case 17: v[i] = m->b_in; break; case 18: v[i] = m->b_in ^ (bool)(m->n % 2); break;)

fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String v[], size_t nv) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == 19) v[i] = m->s_in;
        else if (vr[i] == 20) { snprintf(m->s_out, sizeof m->s_out, "%s/%ld", m->s_in, m->n); v[i] = m->s_out; }
        else return fmi3Error;
    }
    return fmi3OK;
}

#define SETTER(T, FN, EXPR) \
fmi3Status FN(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const T v[], size_t nv) { \
    Inst *m = (Inst *)c; if (nv != nvr) return fmi3Error; \
    for (size_t i = 0; i < nvr; i++) { switch (vr[i]) { EXPR default: return fmi3Error; } } return fmi3OK; }

SETTER(fmi3Float64, fmi3SetFloat64, case 1: m->f64_in = v[i]; break; case 3: m->gain = v[i]; break;
    case 23: m->terminate_at = v[i]; break; case 24: m->discard_at = v[i]; break;)
SETTER(fmi3Float32, fmi3SetFloat32, case 5: m->f32_in = v[i]; break;)
SETTER(fmi3Int8, fmi3SetInt8, case 7: m->i8_in = v[i]; break;)
SETTER(fmi3UInt16, fmi3SetUInt16, case 9: m->u16_in = v[i]; break;)
SETTER(fmi3Int32, fmi3SetInt32, case 11: m->i32_in = v[i]; break;)
SETTER(fmi3Int64, fmi3SetInt64, case 13: m->i64_in = v[i]; break; case 21: m->e_in = v[i]; break;)
SETTER(fmi3UInt64, fmi3SetUInt64, case 15: m->u64_in = v[i]; break;)
SETTER(fmi3Boolean, fmi3SetBoolean, case 17: m->b_in = v[i]; break;)

fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String v[], size_t nv) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 19 || !v[i]) return fmi3Error;
        strncpy(m->s_in, v[i], sizeof m->s_in - 1);
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noPrior, fmi3Boolean *event,
                      fmi3Boolean *terminate, fmi3Boolean *early, fmi3Float64 *last) {
    Inst *m = (Inst *)c;
    *event = fmi3False; *terminate = fmi3False; *early = fmi3False;
    if (m->discard_at >= 0.0 && t + h > m->discard_at + 1e-12) {
        *last = t;
        if (m->log) m->log(m->env, fmi3Discard, "logStatusDiscard", "Typed3: cannot step past discard_at");
        return fmi3Discard;
    }
    m->t = t + h; m->n += 1; *last = m->t;
    if (m->terminate_at >= 0.0 && m->t > m->terminate_at + 1e-12) *terminate = fmi3True;
    return fmi3OK;
}

typedef struct { double t; long n; } State;
fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *s) {
    Inst *m = (Inst *)c; State *st = *s ? (State *)*s : (State *)malloc(sizeof(State));
    st->t = m->t; st->n = m->n; *s = st; return fmi3OK;
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState s) {
    Inst *m = (Inst *)c; m->t = ((State *)s)->t; m->n = ((State *)s)->n; return fmi3OK;
}
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *s) { free(*s); *s = NULL; return fmi3OK; }
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState s, size_t *n) { *n = sizeof(State); return fmi3OK; }
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState s, fmi3Byte b[], size_t n) {
    if (n < sizeof(State)) return fmi3Error; memcpy(b, s, sizeof(State)); return fmi3OK;
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte b[], size_t n, fmi3FMUState *s) {
    if (n != sizeof(State)) return fmi3Error;
    *s = malloc(sizeof(State)); memcpy(*s, b, sizeof(State)); return fmi3OK;
}
'''

IMPLEMENTED = set(re.findall(r"(?:fmi3Status|fmi3Instance|void|const char \*)\s*(fmi3\w+)\(", C_BODY)) | \
    {f"fmi3{m}" for m in re.findall(r"^(?:GETTER|SETTER)\(\w+, fmi3(\w+),", C_BODY, flags=re.M)}


def _stubs() -> str:
    return _stubs_except(IMPLEMENTED)


def _stubs_except(implemented: set) -> str:
    """Every function of fmi3FunctionTypes.h not in `implemented`, returning fmi3Error (or NULL): fmpy
    loads them all."""
    header = (Path(fmpy.__file__).parent / "c-code" / "fmi3FunctionTypes.h").read_text()
    header = re.sub(r"/\*.*?\*/", "", header, flags=re.S)
    out = []
    for ret, name, args in re.findall(r"typedef\s+([\w\s\*]+?)\s*fmi3(\w+)TYPE\s*\((.*?)\);", header, flags=re.S):
        fn = f"fmi3{name}"
        if fn in implemented:
            continue
        ret = " ".join(ret.split())
        body = "return fmi3Error;" if ret == "fmi3Status" else "return NULL;" if "*" in ret or ret == "fmi3Instance" \
            else ""
        out.append(f"{ret} {fn}({' '.join(args.split())}) {{ {body} }}")
    return "\n".join(out)


def model_description(step: float = 0.1, stop: float = 1.0) -> str:
    rows = []
    for name, vr, typ, caus, var, start, unit in VARIABLES:
        attrs = [f'name="{name}"', f'valueReference="{vr}"', f'causality="{caus}"', f'variability="{var}"']
        if caus == "parameter":
            attrs.append('initial="exact"')
        if typ == "Enumeration":
            attrs.append('declaredType="Colour"')
        if unit:
            attrs.append(f'unit="{unit}"')
        if typ == "String":
            inner = f'<Start value="{start}"/>' if start is not None else ""
            rows.append(f'    <String {" ".join(attrs)}>{inner}</String>')
            continue
        if start is not None:
            attrs.append(f'start="{start}"')
        rows.append(f'    <{typ} {" ".join(attrs)}/>')
    vrs = {v[0]: v[1] for v in VARIABLES}
    outs = "\n".join(f'    <{kind} valueReference="{vrs[o]}" dependencies="{" ".join(str(vrs[i]) for i in ins)}"/>'
                     for kind in ("Output", "InitialUnknown") for o, ins in FEEDS.items())
    return f'''<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Typed3" instantiationToken="{GUID}" generationTool="aresi-cosim tests"
    variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Typed3" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUState="true"
      canSerializeFMUState="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Colour"><Item name="red" value="1"/><Item name="green" value="2"/><Item name="blue" value="3"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories><Category name="logStatusError"/><Category name="logStatusDiscard"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="{stop}" stepSize="{step}"/>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <ModelStructure>
{outs}
  </ModelStructure>
</fmiModelDescription>
'''


def build(out: Path, name: str = "Typed3") -> Path:
    """Compile Typed3.so and pack <name>.fmu into out/. No fused multiply-add, so that the C arithmetic
    is the one the tests repeat in Python."""
    return pack(out, "Typed3", C_BODY.replace("@GUID@", GUID) + _stubs(), model_description(), fmu_name=name,
                flags=("-Wall", "-ffp-contract=off"), platform="x86_64-linux")


def expected(inputs: dict, params: dict, n: int, t: float) -> dict:
    """The outputs at the point after n steps, at time t, computed here from the definition above."""
    import numpy as np
    gain = params.get("gain", 1.0)
    return {"f64_out": gain * inputs["f64_in"] + t, "t_out": t, "f32_out": float(np.float32(2) * np.float32(inputs["f32_in"])),
            "i8_out": (inputs["i8_in"] + n + 128) % 256 - 128, "u16_out": (inputs["u16_in"] + n) % 65536,
            "i32_out": inputs["i32_in"] + n, "i64_out": inputs["i64_in"] + n, "u64_out": (inputs["u64_in"] + n) % 2 ** 64,
            "b_out": bool(inputs["b_in"]) ^ bool(n % 2), "s_out": f"{inputs['s_in']}/{n}",
            "e_out": (inputs["e_in"] - 1 + n) % 3 + 1}
