"""A compiled FMI 2.0 co-simulation FMU that misbehaves on request, built with gcc in the tests.

pythonfmu FMUs can only return OK or fail a whole call, so the statuses FMI 2.0 defines between
(warning, discard) and the GUID check a compiled FMU makes need an FMU of our own in C. `Faulty`
steps y = t; its Integer parameters choose the fault:

  fail_call    0 none, 1 fmi2EnterInitializationMode, 2 fmi2ExitInitializationMode, 3 fmi2DoStep,
               4 fmi2GetReal, 5 fmi2SetReal
  fail_status  1 warning, 2 discard, 3 error, 4 fatal (the call logs a message with that status first)
  terminate    1: after a discarded step, fmi2GetBooleanStatus(fmi2Terminated) says true;
               2: the same, but the step completes first (its last successful time is its end)
and the Real parameter fail_time: the fault starts at the first call at or after that time.
The FMU refuses to instantiate with another GUID than its own, as FMI 2.0 asks.
"""

from __future__ import annotations

import shutil
import subprocess
import sysconfig
import zipfile
from pathlib import Path

import fmpy

# The functions a test FMU of ours declines (FMU states, derivatives): FMI 2.0 needs them exported
NO_STATES_C = r'''
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) { return fmi2Error; }

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer o[], const fmi2Real v[]) { return fmi2Error; }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer o[], fmi2Real v[]) { return fmi2Error; }
'''

GUID = "{5d0a8f3e-6c1b-4f7e-9a2d-aresi-faulty-01}"

C_SOURCE = r'''
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

#define GUID "@GUID@"
enum { VR_Y = 0, VR_U = 1, VR_FAIL_TIME = 2, VR_FAIL_CALL = 3, VR_FAIL_STATUS = 4, VR_TERMINATE = 5 };

typedef struct {
    const fmi2CallbackFunctions *cb;
    char name[64];
    double t, y, u, fail_time;
    int fail_call, fail_status, terminate, terminated;
} Inst;

static const char *label(int s) {
    static const char *l[] = {"ok", "warning", "discard", "error", "fatal"};
    return (s >= 0 && s <= 4) ? l[s] : "?";
}

/* the configured fault for this call, logged with its status, or fmi2OK */
static fmi2Status fault(Inst *m, int call, const char *fname) {
    if (m->fail_call != call || m->t < m->fail_time - 1e-12) return fmi2OK;
    m->cb->logger(m->cb->componentEnvironment, m->name, (fmi2Status)m->fail_status, "logStatusError",
                  "Faulty: %s returns %s at t = %g s as configured", fname, label(m->fail_status), m->t);
    if (m->fail_status == fmi2Discard && call == 3 && m->terminate) m->terminated = 1;
    return (fmi2Status)m->fail_status;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean loggingOn) {
    if (type != fmi2CoSimulation || !guid || strcmp(guid, GUID) != 0) {
        if (cb && cb->logger)
            cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                       "Faulty: GUID %s does not match this binary's %s", guid ? guid : "(none)", GUID);
        return NULL;
    }
    Inst *m = (Inst *)calloc(1, sizeof(Inst));
    m->cb = cb;
    strncpy(m->name, name, sizeof(m->name) - 1);
    m->fail_time = 0.0;
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) { return fmi2OK; }
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean stopDef, fmi2Real tStop) { ((Inst *)c)->t = t0; return fmi2OK; }
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return fault((Inst *)c, 1, "fmi2EnterInitializationMode"); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Inst *m = (Inst *)c; m->y = m->t; return fault(m, 2, "fmi2ExitInitializationMode");
}
fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++)
        v[i] = vr[i] == VR_Y ? m->y : vr[i] == VR_U ? m->u : vr[i] == VR_FAIL_TIME ? m->fail_time : 0.0;
    return fault(m, 4, "fmi2GetReal");
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++)
        v[i] = vr[i] == VR_FAIL_CALL ? m->fail_call : vr[i] == VR_FAIL_STATUS ? m->fail_status : m->terminate;
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { return fmi2Error; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { return fmi2Error; }
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_U) m->u = v[i];
        else if (vr[i] == VR_FAIL_TIME) m->fail_time = v[i];
    }
    return fault(m, 5, "fmi2SetReal");
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_FAIL_CALL) m->fail_call = v[i];
        else if (vr[i] == VR_FAIL_STATUS) m->fail_status = v[i];
        else if (vr[i] == VR_TERMINATE) m->terminate = v[i];
    }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { return fmi2Error; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { return fmi2Error; }

@NO_STATES@
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noPrior) {
    Inst *m = (Inst *)c;
    m->t = t;
    fmi2Status s = fault(m, 3, "fmi2DoStep");
    if (s == fmi2Discard && m->terminate == 2) { m->t = t + h; m->y = m->t; return s; }
    if (s == fmi2Discard || s >= fmi2Error) return s;
    m->t = t + h;
    m->y = m->t;
    return s;
}
fmi2Status fmi2CancelStep(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    if (k != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Inst *)c)->t; return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) { return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    if (k != fmi2Terminated) return fmi2Discard;
    *v = ((Inst *)c)->terminated ? fmi2True : fmi2False; return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) { return fmi2Discard; }
'''

MODEL_DESCRIPTION = '''<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Faulty" guid="{guid}" generationTool="aresi-cosim tests"
    variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Faulty" canHandleVariableCommunicationStepSize="true"/>
  <LogCategories><Category name="logStatusError"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output" variability="continuous" initial="exact">
      <Real start="0"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="fail_time" valueReference="2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0"/></ScalarVariable>
    <ScalarVariable name="fail_call" valueReference="3" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/></ScalarVariable>
    <ScalarVariable name="fail_status" valueReference="4" causality="parameter" variability="fixed" initial="exact">
      <Integer start="3"/></ScalarVariable>
    <ScalarVariable name="terminate" valueReference="5" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1" dependencies=""/></Outputs>
    <InitialUnknowns><Unknown index="1"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
'''


def compiler() -> str | None:
    return shutil.which(sysconfig.get_config_var("CC").split()[0] if sysconfig.get_config_var("CC") else "gcc") \
        or shutil.which("gcc") or shutil.which("cc")


def pack(out: Path, identifier: str, c_source: str, description: str, fmu_name: str | None = None,
         flags=(), platform: str = "linux64") -> Path:
    """Compile c_source (NO_STATES_C in place of @NO_STATES@) into <identifier>.so, once per folder, and pack
    it with `description` as <fmu_name or identifier>.fmu in out/ (binaries/<platform>/: FMI 3.0 names
    the folder x86_64-linux)."""
    out.mkdir(parents=True, exist_ok=True)
    lib = out / f"{identifier}.so"
    if not lib.is_file():
        src = out / f"{identifier.lower()}.c"
        src.write_text(c_source.replace("@NO_STATES@", NO_STATES_C))
        include = Path(fmpy.__file__).parent / "c-code"
        subprocess.run([compiler(), "-shared", "-fPIC", "-O1", *flags, f"-I{include}", "-o", str(lib), str(src)],
                       check=True, capture_output=True)
    fmu = out / f"{fmu_name or identifier}.fmu"
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("modelDescription.xml", description)
        zf.write(lib, f"binaries/{platform}/{identifier}.so")
    return fmu


def build(out: Path, guid_in_description: str = GUID) -> Path:
    """Compile Faulty.so and pack Faulty.fmu into out/; the model description may carry another GUID."""
    return pack(out, "Faulty", C_SOURCE.replace("@GUID@", GUID), MODEL_DESCRIPTION.format(guid=guid_in_description))
