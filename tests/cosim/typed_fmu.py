"""A compiled FMI 2.0 co-simulation FMU with inputs, outputs and parameters of every FMI 2.0 type,
built with gcc in the tests: what the engine must carry unchanged between FMUs nobody here wrote.

`Typed` counts its steps n (0 at the start, +1 per fmi2DoStep) and at every communication point
gives, from its inputs and parameters:

  r_out = gain * r_in + t                                  Real
  i_out = i_in + i_offset + n                              Integer
  b_out = b_in xor b_invert xor (n odd)                    Boolean
  s_out = s_prefix + s_in + "/" + n                        String
  e_out = (e_in - 1 + n) mod 3 + 1                         Enumeration Colour (red 1, green 2, blue 3)
  t_out = t                                                Real, no input behind it

terminate_at >= 0: the step that would pass that time returns fmi2Discard, with
fmi2GetBooleanStatus(fmi2Terminated) true and fmi2LastSuccessfulTime the step's start, as FMI 2.0
lets an FMU ask the master to end the simulation; discard_at >= 0 does the same without the
request (a step it could not complete). The model description declares one event indicator, which
a co-simulation FMU may, and every output's dependencies.

misbehave (an Integer parameter) makes it give an output FMI 2.0 does not allow, from the first read
on: 1 b_out = 2, 2 b_out = -1, 3 e_out = 7 (no item of Colour), 4 s_out a NULL pointer, 5 s_out bytes
that are not UTF-8.
"""

from __future__ import annotations

from pathlib import Path

from .c_fmu import pack

GUID = "{7c2e9b41-3f5a-4d8e-b1c6-aresi-typed-001}"

C_SOURCE = r'''
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

#define GUID "@GUID@"
enum { R_IN = 0, R_OUT = 1, GAIN = 2, T_OUT = 3, TERMINATE_AT = 4, DISCARD_AT = 5 };   /* Real */
enum { I_IN = 0, I_OUT = 1, I_OFFSET = 2, E_IN = 3, E_OUT = 4, MISBEHAVE = 5 };       /* Integer, Enumeration */
enum { B_IN = 0, B_OUT = 1, B_INVERT = 2 };                                           /* Boolean */
enum { S_IN = 0, S_OUT = 1, S_PREFIX = 2 };                                           /* String */

typedef struct {
    const fmi2CallbackFunctions *cb;
    char name[64];
    double t, r_in, gain, terminate_at, discard_at, last_ok;
    int n, i_in, i_offset, e_in, b_in, b_invert, terminated, misbehave;
    char s_in[256], s_prefix[256], s_out[600];
} Inst;

static int refuse(Inst *m, const char *what, unsigned vr) {
    m->cb->logger(m->cb->componentEnvironment, m->name, fmi2Error, "logStatusError",
                  "Typed: %s has no value reference %u", what, vr);
    return 1;
}

static void set_text(char *dst, size_t n, const char *src) {
    snprintf(dst, n, "%s", src ? src : "");
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean loggingOn) {
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) return NULL;
    Inst *m = (Inst *)calloc(1, sizeof(Inst));
    m->cb = cb;
    snprintf(m->name, sizeof m->name, "%s", name ? name : "");
    m->r_in = 1.5; m->gain = 1.0; m->terminate_at = -1.0; m->discard_at = -1.0;
    m->i_in = 3; m->e_in = 2; m->b_in = 1;
    set_text(m->s_in, sizeof m->s_in, "hello");
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) { return fmi2OK; }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean stopDef, fmi2Real tStop) { ((Inst *)c)->t = t0; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case R_IN: v[i] = m->r_in; break;
        case R_OUT: v[i] = m->gain * m->r_in + m->t; break;
        case GAIN: v[i] = m->gain; break;
        case T_OUT: v[i] = m->t; break;
        case TERMINATE_AT: v[i] = m->terminate_at; break;
        case DISCARD_AT: v[i] = m->discard_at; break;
        default: refuse(m, "fmi2GetReal", vr[i]); return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case I_IN: v[i] = m->i_in; break;
        case I_OUT: v[i] = m->i_in + m->i_offset + m->n; break;
        case I_OFFSET: v[i] = m->i_offset; break;
        case E_IN: v[i] = m->e_in; break;
        case E_OUT: v[i] = m->misbehave == 3 ? 7 : (m->e_in - 1 + m->n) % 3 + 1; break;
        case MISBEHAVE: v[i] = m->misbehave; break;
        default: refuse(m, "fmi2GetInteger", vr[i]); return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case B_IN: v[i] = m->b_in; break;
        case B_OUT: v[i] = m->misbehave == 1 ? 2 : m->misbehave == 2 ? -1 :
            (m->b_in ^ m->b_invert ^ (m->n & 1)) ? fmi2True : fmi2False; break;
        case B_INVERT: v[i] = m->b_invert; break;
        default: refuse(m, "fmi2GetBoolean", vr[i]); return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case S_IN: v[i] = m->s_in; break;
        case S_OUT:
            snprintf(m->s_out, sizeof m->s_out, "%s%s/%d", m->s_prefix, m->s_in, m->n);
            if (m->misbehave == 5) snprintf(m->s_out, sizeof m->s_out, "caf\xe9 \xff");
            v[i] = m->misbehave == 4 ? NULL : m->s_out; break;
        case S_PREFIX: v[i] = m->s_prefix; break;
        default: refuse(m, "fmi2GetString", vr[i]); return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case R_IN: m->r_in = v[i]; break;
        case GAIN: m->gain = v[i]; break;
        case TERMINATE_AT: m->terminate_at = v[i]; break;
        case DISCARD_AT: m->discard_at = v[i]; break;
        default: refuse(m, "fmi2SetReal", vr[i]); return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case I_IN: m->i_in = v[i]; break;
        case I_OFFSET: m->i_offset = v[i]; break;
        case MISBEHAVE: m->misbehave = v[i]; break;
        case E_IN:
            if (v[i] < 1 || v[i] > 3) { refuse(m, "fmi2SetInteger (Colour 1-3)", vr[i]); return fmi2Error; }
            m->e_in = v[i]; break;
        default: refuse(m, "fmi2SetInteger", vr[i]); return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case B_IN: m->b_in = v[i] ? 1 : 0; break;
        case B_INVERT: m->b_invert = v[i] ? 1 : 0; break;
        default: refuse(m, "fmi2SetBoolean", vr[i]); return fmi2Error;
        }
    }
    return fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case S_IN: set_text(m->s_in, sizeof m->s_in, v[i]); break;
        case S_PREFIX: set_text(m->s_prefix, sizeof m->s_prefix, v[i]); break;
        default: refuse(m, "fmi2SetString", vr[i]); return fmi2Error;
        }
    }
    return fmi2OK;
}

@NO_STATES@

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    Inst *m = (Inst *)c;
    m->last_ok = t;
    if (m->terminate_at >= 0 && t + h > m->terminate_at + 1e-9 * h) {
        m->terminated = 1;
        m->cb->logger(m->cb->componentEnvironment, m->name, fmi2OK, "logEvents",
                      "Typed: the simulation ends at t = %g s (terminate_at %g s)", t, m->terminate_at);
        return fmi2Discard;
    }
    if (m->discard_at >= 0 && t + h > m->discard_at + 1e-9 * h) return fmi2Discard;
    m->t = t + h;
    m->n += 1;
    m->last_ok = m->t;
    return fmi2OK;
}
fmi2Status fmi2CancelStep(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    if (k != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Inst *)c)->last_ok; return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) { return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    if (k != fmi2Terminated) return fmi2Discard;
    *v = ((Inst *)c)->terminated ? fmi2True : fmi2False; return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) { return fmi2Discard; }
'''

# (name, vr, type, causality, variability, start)
VARIABLES = [
    ("r_in", 0, "Real", "input", "continuous", "1.5"),
    ("r_out", 1, "Real", "output", "continuous", None),
    ("gain", 2, "Real", "parameter", "fixed", "1.0"),
    ("t_out", 3, "Real", "output", "continuous", None),
    ("terminate_at", 4, "Real", "parameter", "fixed", "-1"),
    ("discard_at", 5, "Real", "parameter", "fixed", "-1"),
    ("i_in", 0, "Integer", "input", "discrete", "3"),
    ("i_out", 1, "Integer", "output", "discrete", None),
    ("i_offset", 2, "Integer", "parameter", "fixed", "0"),
    ("e_in", 3, "Enumeration", "input", "discrete", "2"),
    ("e_out", 4, "Enumeration", "output", "discrete", None),
    ("misbehave", 5, "Integer", "parameter", "fixed", "0"),
    ("b_in", 0, "Boolean", "input", "discrete", "true"),
    ("b_out", 1, "Boolean", "output", "discrete", None),
    ("b_invert", 2, "Boolean", "parameter", "fixed", "false"),
    ("s_in", 0, "String", "input", "discrete", "hello"),
    ("s_out", 1, "String", "output", "discrete", None),
    ("s_prefix", 2, "String", "parameter", "fixed", ""),
]
# each output and the inputs it is computed from (1-based indices into VARIABLES)
FEEDS = {"r_out": ["r_in"], "t_out": [], "i_out": ["i_in"], "e_out": ["e_in"], "b_out": ["b_in"], "s_out": ["s_in"]}
IN_OF = {"r_out": "r_in", "i_out": "i_in", "e_out": "e_in", "b_out": "b_in", "s_out": "s_in"}
TYPES = {name: typ for name, _, typ, *_ in VARIABLES}


def model_description(default_step: float | None = 0.1, stop: float | None = 1.0) -> str:
    index = {v[0]: k + 1 for k, v in enumerate(VARIABLES)}
    rows = []
    for name, vr, typ, caus, var, start in VARIABLES:
        initial = ' initial="exact"' if caus == "parameter" else ' initial="calculated"' if caus == "output" else ""
        attrs = ' declaredType="Colour"' if typ == "Enumeration" else ""
        if start is not None:
            attrs += f' start="{start}"'
        rows.append(f'    <ScalarVariable name="{name}" valueReference="{vr}" causality="{caus}" variability="{var}"'
                    f'{initial}><{typ}{attrs}/></ScalarVariable>')
    outs = "\n".join(f'      <Unknown index="{index[o]}" dependencies="{" ".join(str(index[i]) for i in ins)}"/>'
                     for o, ins in FEEDS.items())
    experiment = " ".join(f'{k}="{v}"' for k, v in (("startTime", 0), ("stopTime", stop), ("stepSize", default_step))
                          if v is not None)
    return f'''<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Typed" guid="{GUID}" generationTool="aresi-cosim tests"
    variableNamingConvention="flat" numberOfEventIndicators="1">
  <CoSimulation modelIdentifier="Typed" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <SimpleType name="Colour"><Enumeration>
      <Item name="red" value="1"/><Item name="green" value="2"/><Item name="blue" value="3"/>
    </Enumeration></SimpleType>
  </TypeDefinitions>
  <LogCategories><Category name="logStatusError"/><Category name="logEvents"/></LogCategories>
  <DefaultExperiment {experiment}/>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
{outs}
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
'''


def build(out: Path, name: str = "Typed", default_step: float | None = 0.1, stop: float | None = 1.0) -> Path:
    """Compile Typed.so and pack <name>.fmu into out/ (the model description's DefaultExperiment as given).
    No fused multiply-add, so that the C arithmetic is the one the tests repeat in Python."""
    return pack(out, "Typed", C_SOURCE.replace("@GUID@", GUID), model_description(default_step, stop), fmu_name=name,
                flags=("-Wall", "-ffp-contract=off"))


def expected(inputs: dict, params: dict, n: int, t: float) -> dict:
    """The outputs at the point after n steps, at time t, computed here from the definition above."""
    gain, i_offset = params.get("gain", 1.0), params.get("i_offset", 0)
    b_invert, s_prefix = params.get("b_invert", False), params.get("s_prefix", "")
    return {"r_out": gain * inputs["r_in"] + t, "t_out": t, "i_out": inputs["i_in"] + i_offset + n,
            "b_out": bool(inputs["b_in"]) ^ bool(b_invert) ^ bool(n % 2),
            "s_out": f"{s_prefix}{inputs['s_in']}/{n}", "e_out": (inputs["e_in"] - 1 + n) % 3 + 1}
