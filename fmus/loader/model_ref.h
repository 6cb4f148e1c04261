/* The loader's hold on the model's Python object (fast_path.c takes it at fmi2Instantiate, on both
 * paths), shared by the files that call the object: fast_path.c and model_refusals.c. */
#ifndef ARESI_MODEL_REF_H
#define ARESI_MODEL_REF_H

#include "cpython_api.h"
#include "guard.h"

typedef struct Plan {
    char kind;          /* 'R' get Real, 'I' get Integer, 'W' set Real */
    size_t n;
    fmi2ValueReference *vr;
    PyObject *fn;       /* the model's prepared reader or writer of this list */
    PyObject *values;   /* a writer's list of values, filled at each call */
    struct Plan *next;
} Plan;

struct ModelRef {
    PyObject *slave;    /* the model's pythonfmu object */
    PyObject *queue;    /* its log queue, the list pythonfmu reads too */
    PyObject *cls;      /* its class */
    Plan *plans;
    int n_plans;
    double last_successful_time;
    int terminated;
};

/* model_ref.c. The model's log queue, delivered and emptied, as pythonfmu does after each call (GIL held). */
void model_deliver_queue(Instance *m, ModelRef *f);
/* A Python exception (or a result that breaks the model's contract) as pythonfmu reports one: the
 * messages logged before it, then one naming it, fmi2Fatal (GIL held). */
fmi2Status model_fatal(Instance *m, ModelRef *f, const char *function, const char *what);

/* model_refusals.c. fmi2ExitInitializationMode through the model's object: 1 with *status set
 * (fmi2Error for a refusal of the model, which it has logged), 0 when the loader holds no object. */
int model_exit_initialization(Instance *m, fmi2Status *status);
/* The model's bytes of a serialized state, taken in the FMI state `word`, checked whole: 1 refused
 * (why says why), 0 accepted, -1 when the loader holds no object to ask. */
int model_state_refusal(Instance *m, const unsigned char *bytes, size_t n, int word, char *why, size_t whyn);

#endif
