"""A compiled FMI 3.0 co-simulation FMU with an event and a Binary input and output, built with gcc in
the tests: what the engine must do when an FMU asks for event handling, and carry bytes unchanged.

`Events3` counts its steps n. The step that passes `event_at` (if >= 0) ends with
eventHandlingNeeded set. Instantiated with eventModeUsed (its model description says hasEventMode
as built), it keeps FMI 3.0's co-simulation modes and refuses, with fmi3Error and a message, what a
mode does not allow: after fmi3ExitInitializationMode it is in Event Mode, where fmi3DoStep is
refused until fmi3EnterStepMode; fmi3EnterEventMode is allowed in Step Mode only. Each event
iteration takes two fmi3UpdateDiscreteStates (the first says discreteStatesNeedUpdate), and the
second one moves `level` up by one; with `stop_at_event`, the update of an event after a step asks to
end the simulation (terminateSimulation). Outputs:

  n_events  = fmi3EnterEventMode calls       Int32
  n_updates = fmi3UpdateDiscreteStates calls Int32
  level     = event iterations completed     Int32
  steps     = n                              Int32
  blob_out  = blob_in followed by the byte n (mod 256)   Binary

Built without event mode (has_event_mode=False) it still sets eventHandlingNeeded at event_at, as a
faulty FMU would, and refuses every event-mode call: an importer must then say it did not handle it.
"""

from __future__ import annotations

from pathlib import Path

from .c_fmu import pack
from .typed_fmu3 import _stubs_except

TOKEN = "{aresi-events3-0001}"

# (name, value reference, FMI type, causality, variability, start)
VARIABLES = [
    ("time", 0, "Float64", "independent", "continuous", None),
    ("event_at", 1, "Float64", "parameter", "fixed", "-1"),
    ("n_events", 2, "Int32", "output", "discrete", None),
    ("n_updates", 3, "Int32", "output", "discrete", None),
    ("level", 4, "Int32", "output", "discrete", None),
    ("steps", 5, "Int32", "output", "discrete", None),
    ("blob_in", 6, "Binary", "input", "discrete", "0a0b"),
    ("blob_out", 7, "Binary", "output", "discrete", None),
    ("stop_at_event", 8, "Boolean", "parameter", "fixed", "false"),
]

C_BODY = r'''
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"

#define TOKEN "@TOKEN@"
#define HAS_EVENT_MODE @HAS_EVENT_MODE@

enum { INIT, EVENT, STEP };

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    int event_mode_used, mode, pending_update;
    double t, event_at;
    int n_events, n_updates, level, steps, asked;
    bool stop_at_event;
    unsigned char blob_in[256], blob_out[257];
    size_t blob_in_size;
} Inst;

static fmi3Status refuse(Inst *m, const char *why) {
    if (m->log) m->log(m->env, fmi3Error, "logStatusError", why);
    return fmi3Error;
}

const char *fmi3GetVersion(void) { return "3.0"; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
        fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
        const fmi3ValueReference required[], size_t nRequired, fmi3InstanceEnvironment env,
        fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update) {
    if (!token || strcmp(token, TOKEN) != 0) return NULL;
    if (eventModeUsed && !HAS_EVENT_MODE) {
        if (log) log(env, fmi3Error, "logStatusError", "Events3: built without event mode");
        return NULL;
    }
    Inst *m = (Inst *)calloc(1, sizeof(Inst));
    m->env = env; m->log = log; m->event_mode_used = eventModeUsed; m->event_at = -1.0;
    m->blob_in[0] = 0x0a; m->blob_in[1] = 0x0b; m->blob_in_size = 2;
    return m;
}

void fmi3FreeInstance(fmi3Instance c) { free(c); }
fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cats[]) { return fmi3OK; }
fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDef, fmi3Float64 tol, fmi3Float64 t0,
                                       fmi3Boolean stopDef, fmi3Float64 tStop) {
    ((Inst *)c)->t = t0; return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    Inst *m = (Inst *)c;
    m->mode = m->event_mode_used ? EVENT : STEP;
    return fmi3OK;
}
fmi3Status fmi3Terminate(fmi3Instance c) { return fmi3OK; }

fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    Inst *m = (Inst *)c;
    if (!m->event_mode_used) return refuse(m, "Events3: fmi3EnterEventMode without eventModeUsed");
    if (m->mode != STEP) return refuse(m, "Events3: fmi3EnterEventMode outside Step Mode");
    m->mode = EVENT; m->n_events += 1; m->asked = 0;
    return fmi3OK;
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *needUpdate, fmi3Boolean *terminate,
        fmi3Boolean *nominalsChanged, fmi3Boolean *valuesChanged, fmi3Boolean *nextDefined, fmi3Float64 *next) {
    Inst *m = (Inst *)c;
    if (m->mode != EVENT) return refuse(m, "Events3: fmi3UpdateDiscreteStates outside Event Mode");
    m->n_updates += 1;
    m->pending_update = !m->pending_update;
    if (!m->pending_update) m->level += 1;
    *needUpdate = m->pending_update ? fmi3True : fmi3False;
    *terminate = m->stop_at_event && m->n_events > 0 ? fmi3True : fmi3False; *nominalsChanged = fmi3False; *valuesChanged = fmi3False; *nextDefined = fmi3False;
    *next = 0.0;
    return fmi3OK;
}

fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    Inst *m = (Inst *)c;
    if (m->mode != EVENT) return refuse(m, "Events3: fmi3EnterStepMode outside Event Mode");
    if (m->pending_update) return refuse(m, "Events3: fmi3EnterStepMode while discrete states need an update");
    m->mode = STEP;
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noPrior, fmi3Boolean *event,
                      fmi3Boolean *terminate, fmi3Boolean *early, fmi3Float64 *last) {
    Inst *m = (Inst *)c;
    *event = fmi3False; *terminate = fmi3False; *early = fmi3False; *last = t;
    if (m->mode != STEP) return refuse(m, "Events3: fmi3DoStep outside Step Mode (fmi3EnterStepMode first)");
    m->t = t + h; m->steps += 1; *last = m->t;
    if (m->event_at >= 0.0 && t <= m->event_at + 1e-12 && m->t > m->event_at + 1e-12) *event = fmi3True;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 v[], size_t nv) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == 0) v[i] = m->t; else if (vr[i] == 1) v[i] = m->event_at; else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 v[], size_t nv) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < nvr; i++) { if (vr[i] == 1) m->event_at = v[i]; else return fmi3Error; }
    return fmi3OK;
}
fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 v[], size_t nv) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < nvr; i++) {
        switch (vr[i]) {
        case 2: v[i] = m->n_events; break; case 3: v[i] = m->n_updates; break;
        case 4: v[i] = m->level; break; case 5: v[i] = m->steps; break; default: return fmi3Error;
        }
    }
    return fmi3OK;
}
fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean v[], size_t nv) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < nvr; i++) { if (vr[i] == 8) v[i] = m->stop_at_event; else return fmi3Error; }
    return fmi3OK;
}
fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Boolean v[], size_t nv) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < nvr; i++) { if (vr[i] == 8) m->stop_at_event = v[i]; else return fmi3Error; }
    return fmi3OK;
}
fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[],
                         fmi3Binary v[], size_t nv) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] == 6) { v[i] = m->blob_in; sizes[i] = m->blob_in_size; }
        else if (vr[i] == 7) {
            memcpy(m->blob_out, m->blob_in, m->blob_in_size);
            m->blob_out[m->blob_in_size] = (unsigned char)(m->steps & 0xff);
            v[i] = m->blob_out; sizes[i] = m->blob_in_size + 1;
        } else return fmi3Error;
    }
    return fmi3OK;
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                         const fmi3Binary v[], size_t nv) {
    Inst *m = (Inst *)c;
    for (size_t i = 0; i < nvr; i++) {
        if (vr[i] != 6 || sizes[i] > sizeof m->blob_in) return fmi3Error;
        memcpy(m->blob_in, v[i], sizes[i]); m->blob_in_size = sizes[i];
    }
    return fmi3OK;
}
'''

IMPLEMENTED = {"fmi3GetVersion", "fmi3InstantiateCoSimulation", "fmi3FreeInstance", "fmi3SetDebugLogging",
               "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate", "fmi3EnterEventMode",
               "fmi3UpdateDiscreteStates", "fmi3EnterStepMode", "fmi3DoStep", "fmi3GetFloat64", "fmi3SetFloat64",
               "fmi3GetInt32", "fmi3GetBoolean", "fmi3SetBoolean", "fmi3GetBinary", "fmi3SetBinary"}


def model_description(has_event_mode: bool) -> str:
    rows = []
    for name, vr, typ, caus, var, start in VARIABLES:
        attrs = f'name="{name}" valueReference="{vr}" causality="{caus}" variability="{var}"'
        if caus == "parameter":
            attrs += ' initial="exact"'
        if typ == "Binary":
            inner = f'<Start value="{start}"/>' if start else ""
            rows.append(f"    <Binary {attrs}>{inner}</Binary>")
        else:
            rows.append(f'    <{typ} {attrs}{f" start={chr(34)}{start}{chr(34)}" if start else ""}/>')
    outs = "\n".join(f'    <{kind} valueReference="{vr}" dependencies="{"6" if name == "blob_out" else ""}"/>'
                     for kind in ("Output", "InitialUnknown")
                     for name, vr, _, caus, _, _ in VARIABLES if caus == "output")
    return f'''<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Events3" instantiationToken="{TOKEN}" generationTool="aresi-cosim tests"
    variableNamingConvention="flat">
  <CoSimulation modelIdentifier="Events3" canHandleVariableCommunicationStepSize="true"
      hasEventMode="{"true" if has_event_mode else "false"}"/>
  <LogCategories><Category name="logStatusError"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
{chr(10).join(rows)}
  </ModelVariables>
  <ModelStructure>
{outs}
  </ModelStructure>
</fmiModelDescription>
'''


def build(out: Path, has_event_mode: bool = True) -> Path:
    """Compile Events3.so (with or without event mode) and pack Events3.fmu into out/."""
    source = C_BODY.replace("@TOKEN@", TOKEN).replace("@HAS_EVENT_MODE@", "1" if has_event_mode else "0")
    return pack(out, "Events3", source + _stubs_except(IMPLEMENTED), model_description(has_event_mode),
                flags=("-Wall",), platform="x86_64-linux")
