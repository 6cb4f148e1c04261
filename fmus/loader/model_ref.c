/* What the loader does with the model's Python object whichever unit calls it (fast_path.c for the
 * calls of every step, model_refusals.c for the model's refusals): deliver the messages the model
 * queued, and report a Python exception as pythonfmu reports one. */
#include <stdio.h>
#include <string.h>

#include "cpython_api.h"
#include "guard.h"
#include "model_ref.h"

static const char *text_of(PyObject *o, PyObject **owned)
{
    *owned = NULL;
    if (!o) return NULL;
    const char *text = py.AsUTF8AndSize(o, NULL);
    if (text) return text;
    py.ErrClear();
    *owned = py.Repr(o);
    text = *owned ? py.AsUTF8AndSize(*owned, NULL) : NULL;
    if (!text) py.ErrClear();
    return text;
}

/* The model's log queue, delivered and emptied, as pythonfmu does after each call. */
void model_deliver_queue(Instance *m, ModelRef *f)
{
    static PyObject *s_status, *s_category, *s_msg; /* interned once, with the GIL held */
    if (!s_msg) {
        s_status = py.InternFromString("status");
        s_category = py.InternFromString("category");
        s_msg = py.InternFromString("msg");
        if (!s_status || !s_category || !s_msg) {
            s_msg = NULL;
            py.ErrClear();
            return;
        }
    }
    Py_ssize_t n = py.ListSize(f->queue);
    if (n <= 0) {
        if (n < 0) py.ErrClear();
        return;
    }
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *msg = py.ListGetItem(f->queue, k); /* borrowed */
        if (!msg) { /* the host's logger called back and emptied the queue */
            py.ErrClear();
            break;
        }
        PyObject *status = py.GetAttr(msg, s_status), *category = py.GetAttr(msg, s_category),
                 *text = py.GetAttr(msg, s_msg);
        long st = status ? py.LongAsLong(status) : fmi2Error;
        if (st < fmi2OK || st > fmi2Pending) st = fmi2Error;
        PyObject *own_cat, *own_text;
        const char *cat = category && category != py.None ? text_of(category, &own_cat) : (own_cat = NULL, NULL);
        const char *body = text_of(text, &own_text);
        py.ErrClear();
        loader_emit(m, (fmi2Status)st, cat, body ? body : "(a message that is not text)");
        if (own_cat) py.DecRef(own_cat);
        if (own_text) py.DecRef(own_text);
        if (status) py.DecRef(status);
        if (category) py.DecRef(category);
        if (text) py.DecRef(text);
    }
    if (py.ListSetSlice(f->queue, 0, n, NULL) != 0) py.ErrClear();
}

/* A Python exception (or a result that breaks the model's contract) as pythonfmu reports one: the
 * messages logged before it, then one naming it, fmi2Fatal. */
fmi2Status model_fatal(Instance *m, ModelRef *f, const char *function, const char *what)
{
    char text[1024];
    if (py.ErrOccurred()) {
        PyObject *type = NULL, *value = NULL, *trace = NULL;
        py.ErrFetch(&type, &value, &trace);
        PyObject *repr = value ? py.Repr(value) : NULL;
        const char *shown = repr ? py.AsUTF8AndSize(repr, NULL) : NULL;
        snprintf(text, sizeof text, "%s: Python exception in the model of '%s': %s", function, m->name,
                 shown ? shown : "(an exception that cannot be shown)");
        py.ErrClear();
        if (repr) py.DecRef(repr);
        if (type) py.DecRef(type);
        if (value) py.DecRef(value);
        if (trace) py.DecRef(trace);
    } else {
        snprintf(text, sizeof text, "%s: the model of '%s' %s", function, m->name, what);
    }
    model_deliver_queue(m, f);
    loader_emit(m, fmi2Fatal, "logStatusFatal", text);
    return fmi2Fatal;
}

