/* Refusals of the model that pythonfmu can only report as fmi2Fatal, asked of the model's object
 * directly so that they are fmi2Error, the instance left as it was (FMI 2.0: after fmi2Error a host
 * may restore a state or reset the instance; after fmi2Fatal it may only free it). On both paths,
 * fast or not, so that the two give the same statuses; where the loader holds no model object
 * (a stub that did not file it), the call goes to pythonfmu as before.
 *
 *   fmi2ExitInitializationMode  the model refuses its parameters or inputs (a guidance given a
 *                               quaternion of norm 0): AresiSlave._aresi_exit_init returns the
 *                               message it has logged, and the instance is in the error state.
 *   fmi2DeSerializeFMUstate     the model's bytes, checked whole before pythonfmu reads them:
 *                               AresiSlave._aresi_state_refusal (fmus/base.py) says why not. */
#include <stdio.h>
#include <string.h>

#include "model_ref.h"

static PyObject *s_exit_init, *s_state_refusal;

static int names(void)
{
    if (!s_exit_init) s_exit_init = py.InternFromString("_aresi_exit_init");
    if (!s_state_refusal) s_state_refusal = py.InternFromString("_aresi_state_refusal");
    return s_exit_init && s_state_refusal ? 0 : -1;
}

/* The text of a str result, copied into `out`; 0 for None; -1 for anything else. */
static int take_text(PyObject *got, char *out, size_t n)
{
    if (got == py.None) return 0;
    const char *text = py.AsUTF8AndSize(got, NULL);
    if (!text) {
        py.ErrClear();
        return -1;
    }
    snprintf(out, n, "%s", text);
    return 1;
}

int model_exit_initialization(Instance *m, fmi2Status *status)
{
    ModelRef *f = m->model;
    if (!f) return 0;
    int gil = py.GILState_Ensure();
    if (names() != 0) {
        py.ErrClear();
        py.GILState_Release(gil);
        return 0;
    }
    PyObject *args[1] = {f->slave};
    PyObject *got = py.VectorcallMethod(s_exit_init, args, 1, NULL);
    char why[8];
    int said = got ? take_text(got, why, sizeof why) : -1;
    if (!got || said < 0) {
        *status = model_fatal(m, f, "fmi2ExitInitializationMode", "could not initialize");
    } else {
        model_deliver_queue(m, f); /* the refusal is among the messages the model logged */
        *status = said ? fmi2Error : fmi2OK;
    }
    if (got) py.DecRef(got);
    py.GILState_Release(gil);
    return 1;
}

int model_state_refusal(Instance *m, const unsigned char *bytes, size_t n, int word, char *why, size_t whyn)
{
    ModelRef *f = m->model;
    if (!f) return -1;
    int gil = py.GILState_Ensure();
    int refused = -1;
    PyObject *data = names() == 0 ? py.BytesFromStringAndSize((const char *)bytes, (Py_ssize_t)n) : NULL;
    PyObject *w = data ? py.LongFromUnsignedLong((unsigned long)word) : NULL;
    PyObject *args[3] = {f->slave, data, w};
    PyObject *got = w ? py.VectorcallMethod(s_state_refusal, args, 3, NULL) : NULL;
    if (got) refused = take_text(got, why, whyn);
    if (refused < 0) { /* a fault of the check itself: the bytes are refused, nothing of them applied */
        snprintf(why, whyn, "the model could not check them");
        refused = 1;
    }
    py.ErrClear();
    model_deliver_queue(m, f);
    if (got) py.DecRef(got);
    if (w) py.DecRef(w);
    if (data) py.DecRef(data);
    py.GILState_Release(gil);
    return refused;
}
