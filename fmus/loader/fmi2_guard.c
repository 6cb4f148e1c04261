/* The fmi2 functions the host calls: each checks the instance and the call against the FMI 2.0
 * co-simulation state machine (section 4.2.4), forwards it to pythonfmu's library, and moves the
 * instance to its next state.
 *
 * Instances and FMU states the host holds are ours, not pythonfmu's: a pointer is looked up among
 * the live ones before anything is read through it, so a second fmi2FreeInstance, a call on a
 * freed instance, a freed FMU state or one of another instance is refused with fmi2Error and a
 * message, and never reaches freed memory. A freed instance keeps a small tombstone (name and
 * logger) so that a late call can still be reported to the host.
 *
 * Logging: pythonfmu's library is always instantiated with logging on, and its messages come
 * through log_from_inner: errors and warnings always go to the host's logger, under FMI's status
 * categories; other messages only while the host has debug logging on for their category.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "guard.h"
#include "model_ref.h"

static pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;
static int g_prepared;              /* 0 not yet, 1 ready, -1 failed (g_report says why) */
static int g_cfg_read;              /* the record was read and is whole: a failure after is Python's */
static char g_report[LOADER_REPORT];
static LoaderConfig g_cfg;          /* the FMU's record (resources/aresi_loader.cfg), read once */
Inner g_inner;
static Instance *g_live;            /* instances not yet freed */
static Instance *g_tombstones;      /* freed ones: their name and logger, for late calls */

/* A message of the inner library: pythonfmu's is finished text, a C runtime's a format with its
 * arguments (pythonfmu_message). A message the build names as a start-up trace of that runtime
 * ("note=") is passed on as the information it is, whatever status the runtime gave it. */
static void log_from_inner(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                           fmi2String category, fmi2String text, ...)
{
    (void)instance;
    Instance *m = (Instance *)env;
    if (!m || !text) return;
    char stack[2048];
    va_list ap;
    va_start(ap, text);
    const char *message = pythonfmu_message(&g_cfg, stack, sizeof stack, text, ap);
    va_end(ap);
    for (int k = 0; k < g_cfg.n_notes; k++) {
        if (!strcmp(message, g_cfg.notes[k])) {
            loader_emit(m, fmi2OK, "logAll", message);
            return;
        }
    }
    loader_emit(m, status, category, message);
}

/* ---- the instance registry ------------------------------------------------------------------- */

static Instance *find_in(Instance *list, const void *c)
{
    for (Instance *m = list; m; m = m->next)
        if ((const void *)m == c) return m;
    return NULL;
}

/* The live instance c, if the call is allowed in its state; otherwise NULL, with a message. */
Instance *checked(fmi2Component c, const char *function, int allowed)
{
    pthread_mutex_lock(&g_lock);
    Instance *m = find_in(g_live, c);
    Instance *dead = m ? NULL : find_in(g_tombstones, c);
    pthread_mutex_unlock(&g_lock);
    if (dead) {
        log_error(dead, "%s: the instance '%s' was freed by fmi2FreeInstance; no call is allowed on it",
                  function, dead->name);
        return NULL;
    }
    if (!m) {
        fprintf(stderr, "%s: %p is not an instance of this FMU (never instantiated here)\n",
                loader_host_call ? loader_host_call : function, c);
        return NULL;
    }
    if (!(m->state & allowed)) {
        log_error(m, "%s is not allowed in the state '%s' (FMI 2.0, section 4.2.4)", function,
                  loader_state_name(m->state));
        return NULL;
    }
    return m;
}

__thread const char *loader_host_call;

fmi2ComponentEnvironment loader_host_env(fmi2Component c)
{
    const Instance *m = (const Instance *)c;
    return m->layered ? m->host_env : NULL;
}

/* A call's outcome moves the instance on: to `next` when it succeeded. */
fmi2Status after(Instance *m, fmi2Status status, int next)
{
    if (status == fmi2Error) m->state = S_ERROR;
    else if (status == fmi2Fatal) m->state = S_FATAL, m->inner_fatal = 1;
    else if (next) m->state = next;
    return status;
}

/* The same for a call the fast path made: pythonfmu saw no exception. */
static fmi2Status after_fast(Instance *m, fmi2Status status, int next)
{
    int inner_fatal = m->inner_fatal;
    after(m, status, next);
    m->inner_fatal = inner_fatal;
    return status;
}

/* ---- loading ------------------------------------------------------------------------------- */

static void teardown(void)
{
    python_flush();
    if (!g_inner.handle) return;
    pythonfmu_before_unload(&g_inner);
    if (!g_live) {
        dlclose(g_inner.handle);
        memset(&g_inner, 0, sizeof g_inner);
        g_prepared = 0;
    }
}

#define BIND(field, symbol)                                                                          \
    do {                                                                                             \
        *(void **)&g_inner.field = dlsym(g_inner.handle, symbol);                                    \
        if (!g_inner.field) report_add(g_report, sizeof g_report, "%s lacks %s", path, symbol);      \
    } while (0)

static int open_inner(const char *dir)
{
    char path[LOADER_PATH + 300];
    snprintf(path, sizeof path, "%s/%s", dir, g_cfg.inner);
    g_inner.handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!g_inner.handle) {
        report_add(g_report, sizeof g_report, "cannot load %s: %s", path, dlerror());
        return -1;
    }
    *(void **)&g_inner.finalize = dlsym(g_inner.handle, "finalizePythonInterpreter");
    BIND(Instantiate, "fmi2Instantiate");
    BIND(FreeInstance, "fmi2FreeInstance");
    BIND(SetupExperiment, "fmi2SetupExperiment");
    BIND(EnterInitializationMode, "fmi2EnterInitializationMode");
    BIND(ExitInitializationMode, "fmi2ExitInitializationMode");
    BIND(Terminate, "fmi2Terminate");
    BIND(Reset, "fmi2Reset");
    BIND(GetReal, "fmi2GetReal");
    BIND(GetInteger, "fmi2GetInteger");
    BIND(GetBoolean, "fmi2GetBoolean");
    BIND(GetString, "fmi2GetString");
    BIND(SetReal, "fmi2SetReal");
    BIND(SetInteger, "fmi2SetInteger");
    BIND(SetBoolean, "fmi2SetBoolean");
    BIND(SetString, "fmi2SetString");
    BIND(GetFMUstate, "fmi2GetFMUstate");
    BIND(SetFMUstate, "fmi2SetFMUstate");
    BIND(FreeFMUstate, "fmi2FreeFMUstate");
    BIND(SerializedFMUstateSize, "fmi2SerializedFMUstateSize");
    BIND(SerializeFMUstate, "fmi2SerializeFMUstate");
    BIND(DeSerializeFMUstate, "fmi2DeSerializeFMUstate");
    BIND(GetDirectionalDerivative, "fmi2GetDirectionalDerivative");
    BIND(SetRealInputDerivatives, "fmi2SetRealInputDerivatives");
    BIND(GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives");
    BIND(DoStep, "fmi2DoStep");
    BIND(CancelStep, "fmi2CancelStep");
    BIND(GetStatus, "fmi2GetStatus");
    BIND(GetRealStatus, "fmi2GetRealStatus");
    BIND(GetIntegerStatus, "fmi2GetIntegerStatus");
    BIND(GetBooleanStatus, "fmi2GetBooleanStatus");
    BIND(GetStringStatus, "fmi2GetStringStatus");
    return g_report[0] ? -1 : 0;
}

/* Once per load of this library: the record (in the resources folder the host named), Python,
 * pythonfmu's library. */
static int prepare(const char *resources)
{
    pthread_mutex_lock(&g_lock);
    if (g_prepared) {
        int ok = g_prepared > 0;
        pthread_mutex_unlock(&g_lock);
        return ok ? 0 : -1;
    }
    g_report[0] = '\0';
    char own[LOADER_PATH], dir[LOADER_PATH], cfg_path[LOADER_PATH + 64];
    int ok = loader_own_path(own, sizeof own) == 0;
    if (!ok) report_add(g_report, sizeof g_report, "cannot locate the FMU's own binary");
    if (ok) {
        snprintf(dir, sizeof dir, "%s", own);
        loader_dirname(dir); /* binaries/<platform> */
        snprintf(cfg_path, sizeof cfg_path, "%s/%s", resources, "aresi_loader.cfg");
        ok = g_cfg_read = loader_read_config(cfg_path, &g_cfg, g_report, sizeof g_report) == 0;
        ok = ok && (!g_cfg.needs_python || python_ensure(&g_cfg, g_report, sizeof g_report) == 0) && open_inner(dir) == 0;
    }
    if (ok) atexit(teardown);
    else if (g_inner.handle) {
        dlclose(g_inner.handle);
        memset(&g_inner, 0, sizeof g_inner);
    }
    g_prepared = ok ? 1 : -1;
    pthread_mutex_unlock(&g_lock);
    return ok ? 0 : -1;
}

/* The resource location as a folder of this FMU's (its record is there), in `path`; otherwise -1 and
 * one message to the host. */
static int resources_folder(const Instance *probe, const char *uri, char *path, size_t n, char *inner_uri,
                            size_t un)
{
    char why[512];
    if (loader_uri_to_path(uri, path, n, why, sizeof why) != 0 ||
        pythonfmu_resources_uri(path, inner_uri, un, why, sizeof why) != 0) {
        log_error(probe, "fmi2Instantiate: %s; give the URI of the unpacked FMU's resources folder, such as "
                         "file:///path/to/fmu/resources", why);
        return -1;
    }
    char cfg[LOADER_PATH + 64];
    snprintf(cfg, sizeof cfg, "%s/aresi_loader.cfg", path);
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode) || stat(cfg, &st) != 0 || !S_ISREG(st.st_mode)) {
        log_error(probe, "fmi2Instantiate: the resource location %s is not this FMU's resources folder "
                         "(no aresi_loader.cfg in %s)", uri, path);
        return -1;
    }
    return 0;
}

const LoaderConfig *loader_config_of(fmi2Component c)
{
    pthread_mutex_lock(&g_lock);
    Instance *m = find_in(g_live, c);
    pthread_mutex_unlock(&g_lock);
    return m ? m->cfg : NULL;
}

/* ---- FMI 2.0: inquiry, creation and destruction --------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean logging_on)
{
    if (!functions || !functions->logger) {
        fprintf(stderr, "fmi2Instantiate: no logger in the callback functions; FMI 2.0 requires one\n");
        return NULL;
    }
    Instance probe = {.cfg = &g_cfg, .name = (char *)(name ? name : ""), .host_logger = functions->logger,
                      .host_env = functions->componentEnvironment};
    if (!name || !*name) {
        log_error(&probe, "fmi2Instantiate: the instance name is empty; FMI 2.0 requires one");
        return NULL;
    }
    if (!pythonfmu_takes_string(name)) {
        /* the refusal names it escaped, and so does the instance name it is logged under */
        char shown[256];
        loader_escape_bytes(name, shown, sizeof shown);
        probe.name = shown;
        log_error(&probe, "fmi2Instantiate: the instance name '%s' is not UTF-8; FMI 2.0 strings are UTF-8", shown);
        return NULL;
    }
    if (type != fmi2CoSimulation) {
        log_error(&probe, "fmi2Instantiate: this FMU supports co-simulation only (fmuType = %d)", (int)type);
        return NULL;
    }
    char folder[LOADER_PATH], inner_uri[LOADER_PATH + 16], probe_why[256];
    if (resources_folder(&probe, resources, folder, sizeof folder, inner_uri, sizeof inner_uri) != 0) return NULL;
    if (prepare(folder) != 0) {
        if (g_cfg.needs_python && g_cfg_read)
            log_error(&probe, "fmi2Instantiate: this FMU needs CPython 3.11 or newer with numpy and scipy, "
                              "and none could be used. Tried: %s", g_report);
        else
            log_error(&probe, "fmi2Instantiate: the FMU cannot start: %s", g_report);
        return NULL;
    }
    if (!guid || strcmp(guid, g_cfg.guid) != 0) {
        char shown[256];
        loader_escape_bytes(guid ? guid : "(null)", shown, sizeof shown);
        log_error(&probe, "fmi2Instantiate: GUID %s does not match this FMU's %s (the model description "
                          "belongs to another build)", shown, g_cfg.guid);
        return NULL;
    }
    int fast = 0;
    if (g_cfg.needs_python) {
        fast = fast_path_choice(&g_cfg, probe_why, sizeof probe_why);
        if (fast < 0) {
            log_error(&probe, "fmi2Instantiate: %s", probe_why);
            return NULL;
        }
    }
    Instance *m = calloc(1, sizeof *m);
    if (!m || !(m->name = strdup(name))) {
        free(m);
        log_error(&probe, "fmi2Instantiate: out of memory");
        return NULL;
    }
    m->cfg = &g_cfg;
    m->state = S_INSTANTIATED;
    m->logging_on = logging_on == fmi2True;
    m->categories = ~0ULL;
    m->host_logger = functions->logger;
    m->host_env = functions->componentEnvironment;
    m->layered = loader_host_call != NULL;
    m->inner_callbacks.logger = log_from_inner;
    m->inner_callbacks.allocateMemory = calloc; /* the host's may be NULL: canNotUseMemoryManagementFunctions */
    m->inner_callbacks.freeMemory = free;
    m->inner_callbacks.stepFinished = NULL;
    m->inner_callbacks.componentEnvironment = m;
    m->inner = g_inner.Instantiate(name, type, guid, inner_uri, &m->inner_callbacks, visible, fmi2True);
    if (g_cfg.needs_python) {
        /* the model's object is taken from the stub's registry even when it is not kept, or when
         * pythonfmu failed after making it: the registry holds no instance of ours for long */
        m->want_fast = fast;
        snprintf(m->fast_why, sizeof m->fast_why, "%s", probe_why);
        fast_path_adopt(m, fast && m->inner, "fmi2Instantiate", m->fast_why);
    }
    if (!m->inner) {
        fast_path_release(m);
        free(m->name);
        free(m);
        return NULL; /* pythonfmu has said why, through log_from_inner */
    }
    pthread_mutex_lock(&g_lock);
    m->next = g_live;
    g_live = m;
    pthread_mutex_unlock(&g_lock);
    return m;
}

void fmi2FreeInstance(fmi2Component c)
{
    if (!c) return; /* FMI 2.0, section 2.1.5: a NULL instance is ignored */
    Instance *m = checked(c, "fmi2FreeInstance", M_ANY_LIVE);
    if (!m) return;
    while (m->boxes) {
        Box *b = m->boxes;
        m->boxes = b->next;
        g_inner.FreeFMUstate(m->inner, &b->inner);
        free(b);
    }
    fast_path_release(m);
    g_inner.FreeInstance(m->inner);
    pthread_mutex_lock(&g_lock);
    for (Instance **p = &g_live; *p; p = &(*p)->next) {
        if (*p == m) {
            *p = m->next;
            break;
        }
    }
    m->inner = NULL;
    m->next = g_tombstones;
    g_tombstones = m;
    pthread_mutex_unlock(&g_lock);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[])
{
    Instance *m = checked(c, "fmi2SetDebugLogging", M_DEBUG_LOGGING);
    if (!m) return fmi2Error;
    unsigned long long mask = n == 0 ? ~0ULL : 0;
    for (size_t k = 0; k < n; k++) {
        int i = categories ? loader_category_index(m->cfg, categories[k]) : -1;
        if (i < 0) {
            char known[LOADER_MAX_CATEGORIES * 66] = "";
            for (int j = 0; j < g_cfg.n_categories; j++) report_add(known, sizeof known, "%s", g_cfg.categories[j]);
            char shown[256];
            loader_escape_bytes(categories && categories[k] ? categories[k] : "(null)", shown, sizeof shown);
            log_error(m, "fmi2SetDebugLogging: unknown log category '%s'; this FMU has %s", shown, known);
            return fmi2Error;
        }
        mask |= 1ULL << i;
    }
    m->logging_on = on == fmi2True;
    m->categories = mask;
    return fmi2OK;
}

/* ---- FMI 2.0: initialization, termination, reset ------------------------------------------- */

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined, fmi2Real tolerance,
                               fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop)
{
    Instance *m = checked(c, "fmi2SetupExperiment", M_SETUP);
    if (!m) return fmi2Error;
    /* an experiment the model could never fly is the caller's error, refused before the model sees it */
    if (!isfinite(start) || (stop_defined && !(stop >= start))) {
        if (stop_defined) log_error(m, "fmi2SetupExperiment: startTime %g s, stopTime %g s: the start must be finite and "
                                       "the stop not before it", start, stop);
        else log_error(m, "fmi2SetupExperiment: startTime %g s is not finite", start);
        return fmi2Error;
    }
    return after(m, g_inner.SetupExperiment(m->inner, tolerance_defined, tolerance, start, stop_defined, stop), 0);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Instance *m = checked(c, "fmi2EnterInitializationMode", M_ENTER_INIT);
    if (!m) return fmi2Error;
    return after(m, g_inner.EnterInitializationMode(m->inner), S_INIT_MODE);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Instance *m = checked(c, "fmi2ExitInitializationMode", M_EXIT_INIT);
    if (!m) return fmi2Error;
    fmi2Status status;
    /* the model's refusal is fmi2Error through its object (model_refusals.c); pythonfmu's is fmi2Fatal */
    if (model_exit_initialization(m, &status)) return after_fast(m, status, S_STEP_COMPLETE);
    return after(m, g_inner.ExitInitializationMode(m->inner), S_STEP_COMPLETE);
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    Instance *m = checked(c, "fmi2Terminate", M_TERMINATE);
    if (!m) return fmi2Error;
    return after(m, g_inner.Terminate(m->inner), S_TERMINATED);
}

fmi2Status fmi2Reset(fmi2Component c)
{
    Instance *m = checked(c, "fmi2Reset", M_RESET);
    if (!m) return fmi2Error;
    fast_path_release(m);
    fmi2Status status = g_inner.Reset(m->inner); /* pythonfmu makes a new object of the model */
    if (g_cfg.needs_python) fast_path_adopt(m, m->want_fast && status <= fmi2Warning, "fmi2Reset", m->fast_why);
    return after(m, status, S_INSTANTIATED);
}

/* ---- FMI 2.0: values ------------------------------------------------------------------------ */

/* A refused value reference or value is the caller's error: fmi2Error, and the instance's state is
 * left as it was (the call changed nothing), so a host may correct the call and go on. */
#define VALUE_CHECKS(function, mask, type, set)                                                       \
    Instance *m = checked(c, function, mask);                                                        \
    if (!m) return fmi2Error;                                                                        \
    if (nvr > 0 && (!vr || !value)) {                                                                \
        log_error(m, "%s: %zu value references but a NULL array", function, nvr);                  \
        return fmi2Error;                                                                            \
    }                                                                                                \
    if (loader_values_refused(m, function, type, set, vr, nvr, value)) return fmi2Error

#define VALUE_CALL(function, mask, field, type, set, ...)                                              \
    VALUE_CHECKS(function, mask, type, set);                                                         \
    return after(m, g_inner.field(m->inner, __VA_ARGS__), 0)

/* The calls a master makes at every step: through the fast path when the instance has one. */
#define FAST_VALUE_CALL(function, mask, field, type, set, fast_fn, ...)                                \
    VALUE_CHECKS(function, mask, type, set);                                                         \
    if (m->fast) return after_fast(m, fast_fn(m, vr, nvr, value), 0);                                \
    return after(m, g_inner.field(m->inner, __VA_ARGS__), 0)

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{ FAST_VALUE_CALL("fmi2GetReal", M_GET, GetReal, 'R', 0, fast_path_get_real, vr, nvr, value); }

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{ FAST_VALUE_CALL("fmi2GetInteger", M_GET, GetInteger, 'I', 0, fast_path_get_integer, vr, nvr, value); }

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{ VALUE_CALL("fmi2GetBoolean", M_GET, GetBoolean, 'B', 0, vr, nvr, value); }

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{ VALUE_CALL("fmi2GetString", M_GET, GetString, 'S', 0, vr, nvr, value); }

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{ FAST_VALUE_CALL("fmi2SetReal", M_SET_REAL, SetReal, 'R', 1, fast_path_set_real, vr, nvr, value); }

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{ VALUE_CALL("fmi2SetInteger", M_SET_OTHER, SetInteger, 'I', 1, vr, nvr, value); }

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{ VALUE_CALL("fmi2SetBoolean", M_SET_OTHER, SetBoolean, 'B', 1, vr, nvr, value); }

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{ VALUE_CALL("fmi2SetString", M_SET_OTHER, SetString, 'S', 1, vr, nvr, value); }

/* ---- FMI 2.0: derivatives, stepping, status ------------------------------------------------- */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[], size_t n_unknown,
                                        const fmi2ValueReference known[], size_t n_known,
                                        const fmi2Real dv_known[], fmi2Real dv_unknown[])
{
    Instance *m = checked(c, "fmi2GetDirectionalDerivative", M_DIRECTIONAL);
    if (!m) return fmi2Error;
    return after(m, g_inner.GetDirectionalDerivative(m->inner, unknown, n_unknown, known, n_known, dv_known,
                                                     dv_unknown), 0);
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    Instance *m = checked(c, "fmi2SetRealInputDerivatives", M_INPUT_DERIVATIVES);
    if (!m) return fmi2Error;
    return after(m, g_inner.SetRealInputDerivatives(m->inner, vr, nvr, order, value), 0);
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    Instance *m = checked(c, "fmi2GetRealOutputDerivatives", M_OUTPUT_DERIVATIVES);
    if (!m) return fmi2Error;
    return after(m, g_inner.GetRealOutputDerivatives(m->inner, vr, nvr, order, value), 0);
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set_prior)
{
    Instance *m = checked(c, "fmi2DoStep", M_DO_STEP);
    if (!m) return fmi2Error;
    /* refused before either path runs, so both answer alike; the model refuses a time that goes back */
    if (!isfinite(t) || !isfinite(h) || h < 0) {
        log_error(m, "fmi2DoStep: currentCommunicationPoint %g s, communicationStepSize %g s: both must be finite "
                     "and the step not negative", t, h);
        return fmi2Error;
    }
    fmi2Status status = m->fast ? fast_path_do_step(m, t, h) : g_inner.DoStep(m->inner, t, h, no_set_prior);
    int next = status == fmi2Discard ? S_STEP_FAILED : status == fmi2Pending ? S_STEP_IN_PROGRESS : S_STEP_COMPLETE;
    return m->fast ? after_fast(m, status, next) : after(m, status, next);
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    Instance *m = checked(c, "fmi2CancelStep", M_CANCEL_STEP);
    if (!m) return fmi2Error;
    return after(m, g_inner.CancelStep(m->inner), S_STEP_CANCELED);
}

/* The inquiries the fast path answers from its own record of the steps it made. */
#define NO_STATUS(m, s, value) 0
#define STATUS_CALL(function, field, type, fast)                                                       \
    fmi2Status function(fmi2Component c, const fmi2StatusKind s, type *value)                         \
    {                                                                                                \
        Instance *m = checked(c, #function, M_STATUS);                                              \
        if (!m) return fmi2Error;                                                                    \
        if (!value) {                                                                                \
            log_error(m, "%s: NULL pointer for the value", #function);                              \
            return fmi2Error;                                                                        \
        }                                                                                            \
        if (fast(m, s, value)) return fmi2OK;                                                        \
        return g_inner.field(m->inner, s, value);                                                    \
    }

STATUS_CALL(fmi2GetStatus, GetStatus, fmi2Status, NO_STATUS)
STATUS_CALL(fmi2GetRealStatus, GetRealStatus, fmi2Real, fast_path_real_status)
STATUS_CALL(fmi2GetIntegerStatus, GetIntegerStatus, fmi2Integer, NO_STATUS)
STATUS_CALL(fmi2GetBooleanStatus, GetBooleanStatus, fmi2Boolean, fast_path_boolean_status)
STATUS_CALL(fmi2GetStringStatus, GetStringStatus, fmi2String, NO_STATUS)
