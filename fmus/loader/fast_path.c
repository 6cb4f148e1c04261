/* The fast path: the calls a master makes at every step (fmi2GetReal, fmi2SetReal, fmi2GetInteger,
 * fmi2DoStep) go from the loader straight to the model's Python object, not through pythonfmu's C++
 * layer. `aresi bench` measured that layer (a Python list built for the references and another for
 * the values at every call, the method looked up by name, four strings made to read the log queue)
 * as most of what an FMI call costs.
 *
 * The object: the stub module of the FMU (fmus/build.py, STUB) files each new instance of the
 * model's class under the thread that made it; right after pythonfmu's fmi2Instantiate (or
 * fmi2Reset, which makes a new one) returns on that thread, the loader takes it from there. The
 * loader checks its instance name, keeps a reference and prepares, per list of value references
 * (kept by content), the model's own reader or writer of that list (fmus/base.py: real_reader,
 * integer_reader, real_writer), the list of references made once, a writer's list of values reused.
 *
 * What pythonfmu does is done the same way: every check of the state machine and of the value gate
 * runs first (fmi2_guard.c, values.c); a Python exception is fmi2Fatal, with the messages the model
 * logged before it and then one naming the exception; do_step's False is fmi2Discard; the model's
 * log queue is delivered after each call, through the same filter as pythonfmu's messages; the
 * status inquiries fmi2LastSuccessfulTime and fmi2Terminated are answered as pythonfmu answers them
 * (NaN before the first step, t + h after a step, t and fmi2Terminated after a discarded one),
 * and fmi2Reset clears them (pythonfmu keeps fmi2Terminated true and reports 0 after a reset).
 * Every other call goes to pythonfmu, on the same object.
 *
 * The choice: `fast_path=1` in aresi_loader.cfg (the build writes it), overridden by the environment
 * variable ARESI_LOADER_FAST_PATH (0: every call through pythonfmu; 1: the fast path), read at each
 * fmi2Instantiate. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cpython_api.h"
#include "guard.h"
#include "model_ref.h"

#define MAX_PLANS 64 /* per instance: a host that never asks for the same list twice starts over */

/* Interned attribute names, made once per process with the GIL held. */
static PyObject *s_take, *s_real_reader, *s_integer_reader, *s_real_writer, *s_do_step, *s_log_queue,
    *s_contract, *s_instance_name;

static int intern_names(void)
{
    if (s_instance_name) return 0;
    s_take = py.InternFromString("_aresi_take");
    s_real_reader = py.InternFromString("real_reader");
    s_integer_reader = py.InternFromString("integer_reader");
    s_real_writer = py.InternFromString("real_writer");
    s_do_step = py.InternFromString("do_step");
    s_log_queue = py.InternFromString("_get_log_queue");
    s_contract = py.InternFromString("_aresi_contract");
    s_instance_name = py.InternFromString("instance_name"); /* last: the mark that all were made */
    return s_take && s_real_reader && s_integer_reader && s_real_writer && s_do_step && s_log_queue &&
                   s_contract && s_instance_name ? 0 : -1;
}

static void clear_plans(ModelRef *f)
{
    while (f->plans) {
        Plan *p = f->plans;
        f->plans = p->next;
        py.DecRef(p->fn);
        if (p->values) py.DecRef(p->values);
        free(p->vr);
        free(p);
    }
    f->n_plans = 0;
}

/* ---- the choice ----------------------------------------------------------------------------- */

int fast_path_choice(const LoaderConfig *cfg, char *why, size_t n)
{
    const char *env = getenv("ARESI_LOADER_FAST_PATH");
    if (env && *env) {
        if (strcmp(env, "0") && strcmp(env, "1")) {
            snprintf(why, n, "ARESI_LOADER_FAST_PATH='%.64s' is not a choice: set it to 1 (the loader's fast path) "
                             "or 0 (every call through pythonfmu), or leave it unset", env);
            return -1;
        }
        if (!strcmp(env, "0")) {
            snprintf(why, n, "ARESI_LOADER_FAST_PATH=0");
            return 0;
        }
    }
    if (!cfg->fast_path || !cfg->slave_module[0]) {
        snprintf(why, n, "this FMU was built without it");
        return 0;
    }
    char missing[64] = "";
    if (cpython_api_load(missing, sizeof missing) != 0) {
        snprintf(why, n, "the interpreter in this process lacks %s", missing);
        return 0;
    }
    snprintf(why, n, env && *env ? "ARESI_LOADER_FAST_PATH=1" : "fast_path=1 in aresi_loader.cfg");
    return 1;
}

/* ---- taking the model's object -------------------------------------------------------------- */

/* Which path the instance's calls take, for a host with debug logging on. */
static void emit_path(const Instance *m, const char *function, const char *why)
{
    if (!m->logging_on || !m->inner) return;
    char text[700];
    if (m->fast)
        snprintf(text, sizeof text, "%s: fmi2GetReal, fmi2SetReal, fmi2GetInteger and fmi2DoStep of '%.200s' take the "
                                    "loader's fast path (%.200s)", function, m->name, why);
    else
        snprintf(text, sizeof text, "%s: every call of '%.200s' goes through pythonfmu (%.200s)", function, m->name,
                 why);
    loader_emit(m, fmi2OK, "logAll", text);
}

/* The object pythonfmu just made on this thread, from the stub's registry (a new reference), or NULL.
 * The stub is looked up among the modules pythonfmu has imported, never imported here: a name read
 * from the FMU's record runs no code. */
static PyObject *take_new_object(const LoaderConfig *cfg)
{
    static PyObject *name;
    if (!name) name = py.InternFromString(cfg->slave_module);
    PyObject *module = name ? py.GetModule(name) : NULL;
    if (!module) {
        py.ErrClear();
        return NULL;
    }
    PyObject *args[1] = {module};
    PyObject *got = py.VectorcallMethod(s_take, args, 1, NULL);
    py.DecRef(module);
    if (!got) py.ErrClear();
    if (got == py.None) {
        py.DecRef(got);
        got = NULL;
    }
    return got;
}

static int has_name(PyObject *slave, const char *name)
{
    PyObject *attr = py.GetAttr(slave, s_instance_name);
    if (!attr) {
        py.ErrClear();
        return 0;
    }
    const char *text = py.AsUTF8AndSize(attr, NULL);
    int same = text && !strcmp(text, name);
    if (!text) py.ErrClear();
    py.DecRef(attr);
    return same;
}

/* The LOADER_CONTRACT the model's object carries (_aresi_contract), or -1. */
static long contract_of(PyObject *slave)
{
    PyObject *attr = py.GetAttr(slave, s_contract);
    long n = attr ? py.LongAsLong(attr) : -1;
    if (attr) py.DecRef(attr);
    if (py.ErrOccurred()) py.ErrClear();
    return n;
}

void fast_path_adopt(Instance *m, int wanted, const char *function, const char *why)
{
    m->fast = 0;
    if (!m->cfg->slave_module[0] || cpython_api_load(NULL, 0) != 0) {
        emit_path(m, function, why);
        return;
    }
    int gil = py.GILState_Ensure();
    PyObject *slave = intern_names() == 0 ? take_new_object(m->cfg) : NULL;
    const char *failed = NULL;
    if (slave && !has_name(slave, m->name)) {
        py.DecRef(slave);
        slave = NULL;
        failed = "the model's object is not this instance's";
    }
    if (slave && contract_of(slave) != LOADER_CONTRACT) {
        py.DecRef(slave);
        slave = NULL;
        failed = "the model's object speaks another loader contract (rebuild the FMU)";
    }
    PyObject *queue = NULL, *cls = NULL;
    if (slave) {
        PyObject *args[1] = {slave};
        queue = py.VectorcallMethod(s_log_queue, args, 1, NULL);
        cls = py.Type(slave);
        ModelRef *f = queue && cls && py.ListSize(queue) >= 0 ? calloc(1, sizeof *f) : NULL;
        if (f) {
            *f = (ModelRef){.slave = slave, .queue = queue, .cls = cls, .last_successful_time = NAN};
            m->model = f;
            m->fast = wanted;
        } else {
            failed = "the model has no log queue";
            py.DecRef(slave);
            if (queue) py.DecRef(queue);
            if (cls) py.DecRef(cls);
        }
    } else if (!failed) {
        failed = "the model's object was not found";
    }
    py.ErrClear();
    py.GILState_Release(gil);
    emit_path(m, function, wanted && failed ? failed : why);
}

void fast_path_release(Instance *m)
{
    ModelRef *f = m->model;
    if (!f) return;
    m->model = NULL;
    m->fast = 0;
    int gil = py.GILState_Ensure();
    clear_plans(f);
    /* after pythonfmu released its references once too often, the loader's own make up for it:
     * releasing them too would free objects still in use */
    if (!pythonfmu_released_references(m)) {
        py.DecRef(f->queue);
        py.DecRef(f->slave);
        py.DecRef(f->cls);
    }
    py.GILState_Release(gil);
    free(f);
}

/* ---- plans ---------------------------------------------------------------------------------- */

static Plan *plan_for(ModelRef *f, char kind, const fmi2ValueReference vr[], size_t n)
{
    for (Plan *p = f->plans; p; p = p->next)
        if (p->kind == kind && p->n == n && !memcmp(p->vr, vr, n * sizeof *vr)) return p;
    if (f->n_plans >= MAX_PLANS) clear_plans(f);
    PyObject *refs = py.ListNew((Py_ssize_t)n);
    if (!refs) return NULL;
    for (size_t k = 0; k < n; k++) {
        PyObject *r = py.LongFromUnsignedLong(vr[k]);
        if (!r || py.ListSetItem(refs, (Py_ssize_t)k, r) != 0) {
            py.DecRef(refs);
            return NULL;
        }
    }
    PyObject *name = kind == 'R' ? s_real_reader : kind == 'I' ? s_integer_reader : s_real_writer;
    PyObject *args[2] = {f->slave, refs};
    PyObject *fn = py.VectorcallMethod(name, args, 2, NULL);
    py.DecRef(refs);
    if (!fn) return NULL;
    Plan *p = calloc(1, sizeof *p);
    fmi2ValueReference *copy = malloc(n ? n * sizeof *vr : 1);
    PyObject *values = kind == 'W' ? py.ListNew((Py_ssize_t)n) : NULL;
    int filled = values != NULL || kind != 'W';
    for (size_t k = 0; values && k < n && filled; k++) {
        PyObject *zero = py.FloatFromDouble(0.0);
        filled = zero && py.ListSetItem(values, (Py_ssize_t)k, zero) == 0;
    }
    if (!p || !copy || !filled) {
        free(p);
        free(copy);
        if (values) py.DecRef(values);
        py.DecRef(fn);
        return NULL;
    }
    memcpy(copy, vr, n * sizeof *vr);
    *p = (Plan){.kind = kind, .n = n, .vr = copy, .fn = fn, .values = values, .next = f->plans};
    f->plans = p;
    f->n_plans++;
    return p;
}

/* ---- the calls ------------------------------------------------------------------------------ */

static fmi2Status read_values(Instance *m, const char *function, char kind, const fmi2ValueReference vr[],
                              size_t n, void *out)
{
    ModelRef *f = m->model;
    if (n == 0) return fmi2OK;
    int gil = py.GILState_Ensure();
    fmi2Status status = fmi2OK;
    Plan *p = plan_for(f, kind, vr, n);
    PyObject *got = p ? py.Vectorcall(p->fn, NULL, 0, NULL) : NULL;
    if (!got) {
        status = model_fatal(m, f, function, "could not read the values");
    } else if (py.ListSize(got) != (Py_ssize_t)n) {
        py.ErrClear();
        status = model_fatal(m, f, function, "returned a number of values other than asked");
    } else {
        for (size_t k = 0; k < n && status == fmi2OK; k++) {
            PyObject *item = py.ListGetItem(got, (Py_ssize_t)k);
            if (kind == 'R') {
                double x = py.FloatAsDouble(item);
                if (x == -1.0 && py.ErrOccurred()) status = model_fatal(m, f, function, "");
                ((fmi2Real *)out)[k] = x;
            } else {
                long x = py.LongAsLong(item);
                if (x == -1 && py.ErrOccurred()) status = model_fatal(m, f, function, "");
                else if (x < -2147483647L - 1 || x > 2147483647L)
                    status = model_fatal(m, f, function, "gave an Integer outside the range of fmi2Integer");
                ((fmi2Integer *)out)[k] = (fmi2Integer)x;
            }
        }
    }
    if (got) py.DecRef(got);
    if (status == fmi2OK) model_deliver_queue(m, f);
    py.GILState_Release(gil);
    return status;
}

fmi2Status fast_path_get_real(Instance *m, const fmi2ValueReference vr[], size_t n, fmi2Real value[])
{
    return read_values(m, "fmi2GetReal", 'R', vr, n, value);
}

fmi2Status fast_path_get_integer(Instance *m, const fmi2ValueReference vr[], size_t n, fmi2Integer value[])
{
    return read_values(m, "fmi2GetInteger", 'I', vr, n, value);
}

fmi2Status fast_path_set_real(Instance *m, const fmi2ValueReference vr[], size_t n, const fmi2Real value[])
{
    ModelRef *f = m->model;
    if (n == 0) return fmi2OK;
    int gil = py.GILState_Ensure();
    fmi2Status status = fmi2OK;
    Plan *p = plan_for(f, 'W', vr, n);
    for (size_t k = 0; p && k < n; k++) {
        PyObject *x = py.FloatFromDouble(value[k]);
        if (!x || py.ListSetItem(p->values, (Py_ssize_t)k, x) != 0) { /* SetItem takes x and drops the old one */
            p = NULL;
            break;
        }
    }
    PyObject *args[1] = {p ? p->values : NULL};
    PyObject *done = p ? py.Vectorcall(p->fn, args, 1, NULL) : NULL;
    if (!done) status = model_fatal(m, f, "fmi2SetReal", "could not set the values");
    else py.DecRef(done);
    if (status == fmi2OK) model_deliver_queue(m, f);
    py.GILState_Release(gil);
    return status;
}

fmi2Status fast_path_do_step(Instance *m, fmi2Real t, fmi2Real h)
{
    ModelRef *f = m->model;
    int gil = py.GILState_Ensure();
    fmi2Status status;
    PyObject *ft = py.FloatFromDouble(t), *fh = py.FloatFromDouble(h);
    PyObject *args[3] = {f->slave, ft, fh};
    PyObject *done = ft && fh ? py.VectorcallMethod(s_do_step, args, 3, NULL) : NULL;
    int ok = done ? py.IsTrue(done) : -1;
    if (ok < 0) {
        status = model_fatal(m, f, "fmi2DoStep", "could not step");
    } else {
        status = ok ? fmi2OK : fmi2Discard;
        f->last_successful_time = ok ? t + h : t;
        f->terminated = !ok;
        model_deliver_queue(m, f);
    }
    if (done) py.DecRef(done);
    if (ft) py.DecRef(ft);
    if (fh) py.DecRef(fh);
    py.GILState_Release(gil);
    return status;
}

int fast_path_real_status(Instance *m, fmi2StatusKind kind, fmi2Real *value)
{
    if (!m->fast || kind != fmi2LastSuccessfulTime) return 0;
    *value = m->model->last_successful_time;
    return 1;
}

int fast_path_boolean_status(Instance *m, fmi2StatusKind kind, fmi2Boolean *value)
{
    if (!m->fast || kind != fmi2Terminated) return 0;
    *value = m->model->terminated ? fmi2True : fmi2False;
    return 1;
}
