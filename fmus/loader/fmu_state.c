/* The FMU states a host holds: boxes of ours around pythonfmu's, kept per instance, so that a freed
 * state or one of another instance is refused before pythonfmu could read it. Serialized states
 * begin with a tag and the instance's state machine state. */
#include <stdlib.h>
#include <string.h>

#include "guard.h"

static Box *find_box(Instance *m, const void *state)
{
    for (Box *b = m->boxes; b; b = b->next)
        if ((const void *)b == state) return b;
    return NULL;
}

/* Serialized states begin with this tag and the instance's state, so that bytes of another FMU, or
 * no state at all, are refused before pythonfmu reads them. */
static const char TAG[4] = {'A', 'R', 'S', '1'};
#define HEADER 8

static Box *state_of(Instance *m, fmi2FMUstate state, const char *function)
{
    Box *b = find_box(m, state);
    if (!b)
        log_error(m, "%s: %p is not a live FMU state of the instance '%s' (freed, or of another instance)",
                  function, (void *)state, m->name);
    return b;
}

/* Put pythonfmu's new state `fresh` into box b (a new box if b is NULL) and hand it to the host. */
static fmi2Status keep(Instance *m, Box *b, fmi2FMUstate fresh, int machine, fmi2FMUstate *state,
                       fmi2Status status, const char *function)
{
    if (!b) {
        if (!(b = calloc(1, sizeof *b))) {
            g_inner.FreeFMUstate(m->inner, &fresh);
            log_error(m, "%s: out of memory", function);
            return fmi2Error;
        }
        b->next = m->boxes;
        m->boxes = b;
    } else {
        g_inner.FreeFMUstate(m->inner, &b->inner);
    }
    b->inner = fresh;
    b->machine = machine;
    *state = b;
    return status;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Instance *m = checked(c, "fmi2GetFMUstate", M_FMU_STATE);
    if (!m) return fmi2Error;
    if (!state) {
        log_error(m, "fmi2GetFMUstate: NULL pointer for the state");
        return fmi2Error;
    }
    Box *b = NULL;
    if (*state && !(b = state_of(m, *state, "fmi2GetFMUstate"))) return fmi2Error;
    fmi2FMUstate fresh = NULL;
    fmi2Status status = g_inner.GetFMUstate(m->inner, &fresh);
    if (status > fmi2Warning) return after(m, status, 0);
    return keep(m, b, fresh, m->state, state, status, "fmi2GetFMUstate");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    Instance *m = checked(c, "fmi2SetFMUstate", M_FMU_STATE);
    if (!m) return fmi2Error;
    Box *b = state_of(m, state, "fmi2SetFMUstate");
    if (!b) return fmi2Error;
    return after(m, g_inner.SetFMUstate(m->inner, b->inner), b->machine);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state)
{
    Instance *m = checked(c, "fmi2FreeFMUstate", M_FMU_STATE);
    if (!m) return fmi2Error;
    if (!state || !*state) return fmi2OK; /* nothing to free: the call has no effect */
    Box *b = state_of(m, *state, "fmi2FreeFMUstate");
    if (!b) return fmi2Error;
    for (Box **p = &m->boxes; *p; p = &(*p)->next) {
        if (*p == b) {
            *p = b->next;
            break;
        }
    }
    fmi2Status status = g_inner.FreeFMUstate(m->inner, &b->inner);
    free(b);
    *state = NULL;
    return after(m, status, 0);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size)
{
    Instance *m = checked(c, "fmi2SerializedFMUstateSize", M_FMU_STATE);
    if (!m) return fmi2Error;
    Box *b = state_of(m, state, "fmi2SerializedFMUstateSize");
    if (!b || !size) return fmi2Error;
    size_t inner = 0;
    fmi2Status status = g_inner.SerializedFMUstateSize(m->inner, b->inner, &inner);
    *size = inner + HEADER;
    return after(m, status, 0);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size)
{
    Instance *m = checked(c, "fmi2SerializeFMUstate", M_FMU_STATE);
    if (!m) return fmi2Error;
    Box *b = state_of(m, state, "fmi2SerializeFMUstate");
    if (!b) return fmi2Error;
    if (!bytes || size < HEADER) {
        log_error(m, "fmi2SerializeFMUstate: a buffer of %zu bytes is too small", size);
        return fmi2Error;
    }
    memcpy(bytes, TAG, 4);
    int machine = b->machine;
    memcpy(bytes + 4, &machine, 4);
    return after(m, g_inner.SerializeFMUstate(m->inner, b->inner, bytes + HEADER, size - HEADER), 0);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate *state)
{
    Instance *m = checked(c, "fmi2DeSerializeFMUstate", M_FMU_STATE);
    if (!m) return fmi2Error;
    if (!state || !bytes || size < HEADER || memcmp(bytes, TAG, 4) != 0) {
        log_error(m, "fmi2DeSerializeFMUstate: the %zu bytes are not a state serialized by this FMU", size);
        return fmi2Error;
    }
    Box *b = NULL;
    if (*state && !(b = state_of(m, *state, "fmi2DeSerializeFMUstate"))) return fmi2Error;
    int machine;
    memcpy(&machine, bytes + 4, 4);
    if (!(machine & M_FMU_STATE)) machine = S_STEP_COMPLETE;
    fmi2FMUstate fresh = NULL;
    fmi2Status status = g_inner.DeSerializeFMUstate(m->inner, bytes + HEADER, size - HEADER, &fresh);
    if (status > fmi2Warning) return after(m, status, 0);
    return keep(m, b, fresh, machine, state, status, "fmi2DeSerializeFMUstate");
}

