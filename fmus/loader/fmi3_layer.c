/* The FMI 3.0 co-simulation API of the loader: a thin layer over its FMI 2.0 calls (fmi2_guard.c),
 * so that both versions share one core: the same state machine, value gate, logging, Python
 * discovery, FMU states and fast path, and the same model object behind them.
 *
 * Each fmi3 call translates its arguments and calls the loader's own fmi2 function, which checks it:
 * fmi3EnterInitializationMode is fmi2SetupExperiment then fmi2EnterInitializationMode, Float64 is
 * Real, Int32 is Integer, a Boolean array is converted element by element, fmi3DoStep reports
 * fmi2Discard's fmi2Terminated and last successful time in its out-arguments. The handle a host
 * holds is the loader's fmi2 instance; beside it this layer keeps what FMI 3.0 adds: the host's
 * logMessage callback and environment, and the time the independent variable `time` reads (its
 * value reference is the first after every variable of the record). An FMU of ours has no event
 * mode, clocks, arrays or model exchange: those calls are refused with fmi3Error and one message.
 *
 * The core's messages name the FMI 2.0 call it checked, in FMI 2.0's words; the host made an FMI
 * 3.0 call. Each message is told to it in its own terms (host_terms): the fmi3 call it made, FMI 3.0
 * instead of 2.0, the instantiation token instead of the GUID, its resource path instead of the URI
 * the core was given.
 */
#define _GNU_SOURCE
#include <pthread.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "guard.h"

typedef struct Side {
    fmi2Component c;                  /* the loader's instance: every call goes through its guards */
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    fmi2CallbackFunctions callbacks;  /* what the loader's instance holds on to */
    double time;
    int time_known;                   /* 0 after restoring a state of unknown time (a deserialized one) */
    struct { fmi3FMUState state; double time; } taken[64];  /* the time of each state taken, by handle */
    int freed;                        /* kept after fmi3FreeInstance: the loader's tombstone logs through it */
    const char *uri, *path;           /* while instantiating: the URI the core reads, the host's path */
    struct Side *next;
} Side;

static pthread_mutex_t g_sides_lock = PTHREAD_MUTEX_INITIALIZER;
static Side *g_sides;
static unsigned int g_time_vr = ~0u; /* `time`'s value reference, once an instance has been made */

static Side *side_of(fmi3Instance c)
{
    pthread_mutex_lock(&g_sides_lock);
    Side *s = g_sides;
    while (s && (s->c != c || s->freed)) s = s->next;
    pthread_mutex_unlock(&g_sides_lock);
    return s;
}

/* The core's words and the FMI 3.0 host's, longest first where one holds another. A call's name is
 * replaced only as a whole word (fmi2GetReal, not the start of fmi2GetRealStatus). */
static const char *const g_terms[][2] = {
    {"give the URI of the unpacked FMU's resources folder, such as file:///path/to/fmu/resources",
     "give the path of the unpacked FMU's resources folder, such as /path/to/fmu/resources/"},
    {"the resource location", "the resource path"},
    {"FMI 2.0, section 4.2.4", "FMI 3.0, the co-simulation state machine"},
    {"FMI 2.0", "FMI 3.0"},
    {"GUID", "instantiation token"},
    {"no Real variable", "no Float64 variable"},
    {"no Integer variable", "no Int32 variable"},
    {"fmi2Instantiate", "fmi3InstantiateCoSimulation"},
    {"fmi2FreeInstance", "fmi3FreeInstance"},
    {"fmi2SetupExperiment", "fmi3EnterInitializationMode"},
    {"fmi2EnterInitializationMode", "fmi3EnterInitializationMode"},
    {"fmi2ExitInitializationMode", "fmi3ExitInitializationMode"},
    {"fmi2Terminate", "fmi3Terminate"},
    {"fmi2Reset", "fmi3Reset"},
    {"fmi2GetReal", "fmi3GetFloat64"},
    {"fmi2SetReal", "fmi3SetFloat64"},
    {"fmi2GetInteger", "fmi3GetInt32"},
    {"fmi2SetInteger", "fmi3SetInt32"},
    {"fmi2Integer", "fmi3Int32"},
    {"fmi2GetBoolean", "fmi3GetBoolean"},
    {"fmi2SetBoolean", "fmi3SetBoolean"},
    {"fmi2GetString", "fmi3GetString"},
    {"fmi2SetString", "fmi3SetString"},
    {"fmi2GetFMUstate", "fmi3GetFMUState"},
    {"fmi2SetFMUstate", "fmi3SetFMUState"},
    {"fmi2FreeFMUstate", "fmi3FreeFMUState"},
    {"fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"},
    {"fmi2SerializeFMUstate", "fmi3SerializeFMUState"},
    {"fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"},
    {"fmi2DoStep", "fmi3DoStep"},
    {"fmi2SetDebugLogging", "fmi3SetDebugLogging"},
};

static int word_char(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'); }

/* `text` in the FMI 3.0 host's terms, into out (cut at n - 1 bytes). */
static void host_terms(const Side *s, const char *text, char *out, size_t n)
{
    size_t k = 0;
    while (*text && k + 1 < n) {
        const char *from = NULL, *to = NULL;
        if (s->uri && *s->uri && !strncmp(text, s->uri, strlen(s->uri))) {
            from = s->uri, to = s->path;
        } else {
            for (size_t j = 0; j < sizeof g_terms / sizeof g_terms[0]; j++) {
                size_t m = strlen(g_terms[j][0]);
                if (strncmp(text, g_terms[j][0], m) != 0) continue;
                if (!strncmp(g_terms[j][0], "fmi2", 4) && word_char(text[m])) continue;
                from = g_terms[j][0], to = g_terms[j][1];
                break;
            }
        }
        if (!from) {
            out[k++] = *text++;
            continue;
        }
        for (const char *p = to; *p && k + 1 < n; p++) out[k++] = *p;
        text += strlen(from);
    }
    out[k] = '\0';
}

/* The loader's messages, in FMI 2.0's logger form (a format and its arguments), to the host's
 * FMI 3.0 logMessage (the text, in the host's terms). */
static void to_log_message(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                           fmi2String category, fmi2String message, ...)
{
    (void)instance;
    Side *s = (Side *)env;
    if (!s || !s->log || !message) return;
    char text[4096], told[6144];
    va_list ap;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    host_terms(s, text, told, sizeof told);
    s->log(s->env, (fmi3Status)status, category ? category : "", told);
}

/* The layer's record of c for a call to `function`: NULL, said on stderr in the host's terms (there
 * is no logger to say it to), when c is no instance this layer made; a freed one's record (the core
 * reports a call on a freed instance, through its tombstone) when c was freed and not made again. */
static Side *side_for(fmi3Instance c, const char *function)
{
    Side *found = NULL;
    pthread_mutex_lock(&g_sides_lock);
    for (Side *s = g_sides; c && s; s = s->next) {
        if (s->c != c) continue;
        found = s;
        if (!s->freed) break;  /* an instance made again at a freed one's address is the live one */
    }
    pthread_mutex_unlock(&g_sides_lock);
    if (!found) fprintf(stderr, "%s: %p is not an instance of this FMU (never instantiated here)\n", function, c);
    return found;
}

static int known(fmi3Instance c, const char *function) { return side_for(c, function) != NULL; }

/* A call of the core made for the host's call `name`, under which the core says that c is no
 * instance of ours (the name is set before the call runs, and cleared after it). */
static fmi3Status core_done(fmi2Status st)
{
    loader_host_call = NULL;
    return (fmi3Status)st;
}
#define core_call(name, call) (loader_host_call = (name), core_done(call))

static void refuse(fmi3Instance c, const char *function, const char *why)
{
    Side *s = side_of(c);
    if (s && s->log) {
        char text[512];
        snprintf(text, sizeof text, "%s: %s", function, why);
        s->log(s->env, fmi3Error, "logStatusError", text);
    } else {
        fprintf(stderr, "%s: %s\n", function, why);
    }
}

/* A resources path (FMI 3.0) as the file URI the FMI 2.0 core reads: every byte but the unreserved
 * ones and '/' percent-escaped. */
static int path_to_uri(const char *path, char *uri, size_t n)
{
    static const char hex[] = "0123456789ABCDEF";
    size_t k = (size_t)snprintf(uri, n, "file://");
    for (const unsigned char *p = (const unsigned char *)path; *p; p++) {
        int plain = (*p >= 'A' && *p <= 'Z') || (*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') ||
                    strchr("-._~/", *p);
        if (k + 4 >= n) return -1;
        if (plain) {
            uri[k++] = (char)*p;
        } else {
            uri[k++] = '%';
            uri[k++] = hex[*p >> 4];
            uri[k++] = hex[*p & 15];
        }
    }
    uri[k] = 0;
    return 0;
}

/* ---- inquiry, creation and destruction --------------------------------------------------------- */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources,
                                         fmi3Boolean visible, fmi3Boolean logging_on, fmi3Boolean event_mode_used,
                                         fmi3Boolean early_return_allowed, const fmi3ValueReference required[],
                                         size_t n_required, fmi3InstanceEnvironment env,
                                         fmi3LogMessageCallback log, fmi3IntermediateUpdateCallback update)
{
    (void)early_return_allowed;  /* allowed or not, this FMU never returns early */
    if (event_mode_used) {
        if (log) log(env, fmi3Error, "logStatusError", "fmi3InstantiateCoSimulation: this FMU has no event mode "
                                                       "(hasEventMode=\"false\"): instantiate it with eventModeUsed false");
        return NULL;
    }
    if (n_required > 0) {
        if (log) log(env, fmi3Error, "logStatusError", "fmi3InstantiateCoSimulation: this FMU provides no "
                                                       "intermediate update: no variable can be required for it");
        return NULL;
    }
    Side *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    s->env = env;
    s->log = log;
    s->callbacks.logger = to_log_message;
    s->callbacks.allocateMemory = calloc;
    s->callbacks.freeMemory = free;
    s->callbacks.componentEnvironment = s;
    /* FMI 3.0 gives a path, FMI 2.0 a URI: what is no absolute path is refused here, in a path's terms */
    const char *bad = !resources ? "is NULL" : !*resources ? "is empty" : resources[0] != '/' ? "is not absolute" : NULL;
    char uri[LOADER_PATH * 3 + 16];
    if (!bad && path_to_uri(resources, uri, sizeof uri) != 0) bad = "is too long";
    if (bad) {
        if (log) {
            char shown[256] = "", text[512];
            if (resources && *resources) {  /* the path as given: as it is if UTF-8, its bytes escaped if not */
                shown[0] = ' ';
                if (loader_valid_utf8(resources) && strlen(resources) < sizeof shown - 1)  /* whole: never cut in a character */
                    snprintf(shown + 1, sizeof shown - 1, "%s", resources);
                else loader_escape_bytes(resources, shown + 1, sizeof shown - 1);
            }
            snprintf(text, sizeof text, "fmi3InstantiateCoSimulation: the resource path%s %s; give the path of the "
                                        "unpacked FMU's resources folder, such as /path/to/fmu/resources/", shown, bad);
            log(env, fmi3Error, "logStatusError", text);
        }
        free(s);
        return NULL;
    }
    s->uri = uri;
    s->path = resources;
    loader_host_call = "fmi3InstantiateCoSimulation";
    fmi2Component c = fmi2Instantiate(name, fmi2CoSimulation, token, uri, &s->callbacks,
                                      visible ? fmi2True : fmi2False, logging_on ? fmi2True : fmi2False);
    loader_host_call = NULL;
    s->uri = s->path = NULL;
    if (!c) {
        /* the loader said why, through this Side's logger; a late message has nowhere else to go */
        s->freed = 1;
        pthread_mutex_lock(&g_sides_lock);
        s->next = g_sides;
        g_sides = s;
        pthread_mutex_unlock(&g_sides_lock);
        return NULL;
    }
    s->c = c;
    s->time_known = 1;
    const LoaderConfig *cfg = loader_config_of(c);
    unsigned int time_vr = 0; /* the same for every instance: the record is the library's */
    for (int k = 0; cfg && k < cfg->n_vars; k++)
        if (cfg->vars[k].vr + 1 > time_vr) time_vr = cfg->vars[k].vr + 1;
    g_time_vr = time_vr;
    pthread_mutex_lock(&g_sides_lock);
    s->next = g_sides;
    g_sides = s;
    pthread_mutex_unlock(&g_sides_lock);
    return c;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources,
                                          fmi3Boolean visible, fmi3Boolean logging_on, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback log)
{
    if (log) log(env, fmi3Error, "logStatusError", "fmi3InstantiateModelExchange: this FMU supports co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean logging_on,
                                               fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                               fmi3ClockUpdateCallback clock_update,
                                               fmi3LockPreemptionCallback lock, fmi3UnlockPreemptionCallback unlock)
{
    if (log) log(env, fmi3Error, "logStatusError", "fmi3InstantiateScheduledExecution: this FMU supports co-simulation only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance c)
{
    if (!c || !known(c, "fmi3FreeInstance")) return; /* FMI 3.0: a NULL instance is ignored */
    Side *s = side_of(c);
    fmi2FreeInstance(c);
    if (s) s->freed = 1;
}

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String categories[])
{
    if (!known(c, "fmi3SetDebugLogging")) return fmi3Error;
    return (fmi3Status)fmi2SetDebugLogging(c, on ? fmi2True : fmi2False, n, categories);
}

/* ---- the state machine ------------------------------------------------------------------------- */

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolerance_defined, fmi3Float64 tolerance,
                                       fmi3Float64 start, fmi3Boolean stop_defined, fmi3Float64 stop)
{
    Side *s = side_for(c, "fmi3EnterInitializationMode");
    if (!s) return fmi3Error;
    if (s->freed) s = NULL; /* the core reports the call */
    fmi2Status a = fmi2SetupExperiment(c, tolerance_defined ? fmi2True : fmi2False, tolerance, start,
                                       stop_defined ? fmi2True : fmi2False, stop);
    if (a > fmi2Warning) return (fmi3Status)a;
    if (s) {
        s->time = start;
        s->time_known = 1;
    }
    fmi2Status b = fmi2EnterInitializationMode(c);
    return (fmi3Status)(b > a ? b : a);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c)
{
    if (!known(c, "fmi3ExitInitializationMode")) return fmi3Error;
    return (fmi3Status)fmi2ExitInitializationMode(c);
}

fmi3Status fmi3Terminate(fmi3Instance c)
{
    if (!known(c, "fmi3Terminate")) return fmi3Error;
    return (fmi3Status)fmi2Terminate(c);
}

fmi3Status fmi3Reset(fmi3Instance c)
{
    Side *s = side_for(c, "fmi3Reset");
    if (!s) return fmi3Error;
    if (s->freed) s = NULL; /* the core reports the call */
    fmi2Status st = fmi2Reset(c);
    if (s && st <= fmi2Warning) {
        s->time = 0.0;
        s->time_known = 1;
    }
    return (fmi3Status)st;
}

/* The calls of every step (fmi3DoStep, fmi3Get/SetFloat64, fmi3Get/SetInt32) go straight to the
 * core, which checks the instance, with the host's call named for a pointer that is none; the layer's
 * record is read only after the core's call succeeded, through the instance it proved live. */
fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_set_prior,
                      fmi3Boolean *event_handling_needed, fmi3Boolean *terminate, fmi3Boolean *early_return,
                      fmi3Float64 *last_successful_time)
{
    if (!event_handling_needed || !terminate || !early_return || !last_successful_time) {
        if (known(c, "fmi3DoStep"))
            refuse(c, "fmi3DoStep", "an out-argument is NULL (eventHandlingNeeded, terminateSimulation, earlyReturn "
                                    "and lastSuccessfulTime must each point to a variable)");
        return fmi3Error;
    }
    *event_handling_needed = fmi3False;
    *terminate = fmi3False;
    *early_return = fmi3False;
    *last_successful_time = t;
    loader_host_call = "fmi3DoStep";
    fmi2Status st = fmi2DoStep(c, t, h, no_set_prior ? fmi2True : fmi2False);
    loader_host_call = NULL;
    if (st <= fmi2Warning) {
        *last_successful_time = t + h;
        Side *s = (Side *)loader_host_env(c);
        if (s) {
            s->time = t + h;
            s->time_known = 1;
        }
    } else if (st == fmi2Discard) {
        fmi2Boolean ended = fmi2False;
        fmi2Real last = t;
        if (fmi2GetBooleanStatus(c, fmi2Terminated, &ended) == fmi2OK) *terminate = ended ? fmi3True : fmi3False;
        if (fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &last) == fmi2OK) *last_successful_time = last;
    }
    return (fmi3Status)st;
}

/* ---- values ------------------------------------------------------------------------------------ */

static int scalars(fmi3Instance c, const char *function, size_t nvr, size_t nvalues)
{
    if (nvr == nvalues) return 1;
    char why[160];
    snprintf(why, sizeof why, "%zu values for %zu value references: this FMU has no arrays", nvalues, nvr);
    refuse(c, function, why);
    return 0;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 v[], size_t nv)
{
    size_t k = 0;
    while (k < nvr && vr[k] != g_time_vr) k++;
    if (k == nvr && nvr == nv) {
        loader_host_call = "fmi3GetFloat64";
        fmi2Status st = fmi2GetReal(c, vr, nvr, v);
        loader_host_call = NULL;
        return (fmi3Status)st;
    }
    Side *s = side_for(c, "fmi3GetFloat64");
    if (!s) return fmi3Error;
    if (s->freed) s = NULL; /* the core reports the call */
    if (!scalars(c, "fmi3GetFloat64", nvr, nv)) return fmi3Error;
    if (!s) return (fmi3Status)fmi2GetReal(c, vr, nvr, v);
    if (!s->time_known) {
        refuse(c, "fmi3GetFloat64", "the time of the FMU state set last is not known (it was deserialized): "
                                    "time reads again after the next fmi3DoStep");
        return fmi3Error;
    }
    /* `time` among them: it is this layer's; the rest the core's, in one call */
    fmi2ValueReference *rest = malloc((nvr ? nvr : 1) * sizeof *rest);
    fmi2Real *got = malloc((nvr ? nvr : 1) * sizeof *got);
    if (!rest || !got) {
        free(rest);
        free(got);
        return fmi3Error;
    }
    size_t m = 0;
    for (size_t i = 0; i < nvr; i++)
        if (vr[i] != g_time_vr) rest[m++] = vr[i];
    fmi2Status st = m ? fmi2GetReal(c, rest, m, got) : fmi2OK;
    if (st <= fmi2Warning) {
        for (size_t i = 0, j = 0; i < nvr; i++) v[i] = vr[i] == g_time_vr ? s->time : got[j++];
    }
    free(rest);
    free(got);
    return (fmi3Status)st;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Float64 v[], size_t nv)
{
    for (size_t i = 0; i < nvr; i++)
        if (vr[i] == g_time_vr) {
            Side *s = side_for(c, "fmi3SetFloat64");
            if (!s) return fmi3Error;
            if (s->freed) break; /* the core reports the call */
            refuse(c, "fmi3SetFloat64", "time is the independent variable: it cannot be set");
            return fmi3Error;
        }
    if (nvr != nv) {
        if (known(c, "fmi3SetFloat64")) scalars(c, "fmi3SetFloat64", nvr, nv);
        return fmi3Error;
    }
    return core_call("fmi3SetFloat64", fmi2SetReal(c, vr, nvr, v));
}

fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 v[], size_t nv)
{
    if (nvr != nv) {
        if (known(c, "fmi3GetInt32")) scalars(c, "fmi3GetInt32", nvr, nv);
        return fmi3Error;
    }
    return core_call("fmi3GetInt32", fmi2GetInteger(c, vr, nvr, (fmi2Integer *)v));
}

fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 v[], size_t nv)
{
    if (nvr != nv) {
        if (known(c, "fmi3SetInt32")) scalars(c, "fmi3SetInt32", nvr, nv);
        return fmi3Error;
    }
    return core_call("fmi3SetInt32", fmi2SetInteger(c, vr, nvr, (const fmi2Integer *)v));
}

fmi3Status fmi3GetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean v[], size_t nv)
{
    if (!known(c, "fmi3GetBoolean")) return fmi3Error;
    if (!scalars(c, "fmi3GetBoolean", nvr, nv)) return fmi3Error;
    fmi2Boolean *got = malloc((nvr ? nvr : 1) * sizeof *got);
    if (!got) return fmi3Error;
    fmi2Status st = fmi2GetBoolean(c, vr, nvr, got);
    if (st <= fmi2Warning)
        for (size_t i = 0; i < nvr; i++) v[i] = got[i] ? fmi3True : fmi3False;
    free(got);
    return (fmi3Status)st;
}

fmi3Status fmi3SetBoolean(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Boolean v[], size_t nv)
{
    if (!known(c, "fmi3SetBoolean")) return fmi3Error;
    if (!scalars(c, "fmi3SetBoolean", nvr, nv)) return fmi3Error;
    fmi2Boolean *put = malloc((nvr ? nvr : 1) * sizeof *put);
    if (!put) return fmi3Error;
    for (size_t i = 0; i < nvr; i++) put[i] = v[i] ? fmi2True : fmi2False;
    fmi2Status st = fmi2SetBoolean(c, vr, nvr, put);
    free(put);
    return (fmi3Status)st;
}

fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String v[], size_t nv)
{
    if (!known(c, "fmi3GetString")) return fmi3Error;
    if (!scalars(c, "fmi3GetString", nvr, nv)) return fmi3Error;
    return (fmi3Status)fmi2GetString(c, vr, nvr, v);
}

fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String v[], size_t nv)
{
    if (!known(c, "fmi3SetString")) return fmi3Error;
    if (!scalars(c, "fmi3SetString", nvr, nv)) return fmi3Error;
    return (fmi3Status)fmi2SetString(c, vr, nvr, v);
}

/* The types this FMU declares no variable of: refused by value reference, as the core refuses one
 * of a type it has no variable of. */
#define NO_SUCH_TYPE(FN, T, CONST, TYPE)                                                                      \
    fmi3Status FN(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, CONST T v[], size_t nv)            \
    {                                                                                                          \
        char why[128];                                                                                         \
        snprintf(why, sizeof why, "no " TYPE " variable has the value reference %u", nvr ? vr[0] : 0u);        \
        refuse(c, #FN, why);                                                                                   \
        return fmi3Error;                                                                                      \
    }
NO_SUCH_TYPE(fmi3GetFloat32, fmi3Float32, , "Float32")
NO_SUCH_TYPE(fmi3GetInt8, fmi3Int8, , "Int8")
NO_SUCH_TYPE(fmi3GetUInt8, fmi3UInt8, , "UInt8")
NO_SUCH_TYPE(fmi3GetInt16, fmi3Int16, , "Int16")
NO_SUCH_TYPE(fmi3GetUInt16, fmi3UInt16, , "UInt16")
NO_SUCH_TYPE(fmi3GetUInt32, fmi3UInt32, , "UInt32")
NO_SUCH_TYPE(fmi3GetInt64, fmi3Int64, , "Int64")
NO_SUCH_TYPE(fmi3GetUInt64, fmi3UInt64, , "UInt64")
NO_SUCH_TYPE(fmi3SetFloat32, fmi3Float32, const, "Float32")
NO_SUCH_TYPE(fmi3SetInt8, fmi3Int8, const, "Int8")
NO_SUCH_TYPE(fmi3SetUInt8, fmi3UInt8, const, "UInt8")
NO_SUCH_TYPE(fmi3SetInt16, fmi3Int16, const, "Int16")
NO_SUCH_TYPE(fmi3SetUInt16, fmi3UInt16, const, "UInt16")
NO_SUCH_TYPE(fmi3SetUInt32, fmi3UInt32, const, "UInt32")
NO_SUCH_TYPE(fmi3SetInt64, fmi3Int64, const, "Int64")
NO_SUCH_TYPE(fmi3SetUInt64, fmi3UInt64, const, "UInt64")

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t sizes[],
                         fmi3Binary v[], size_t nv)
{
    refuse(c, "fmi3GetBinary", "this FMU declares no Binary variable");
    return fmi3Error;
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t sizes[],
                         const fmi3Binary v[], size_t nv)
{
    refuse(c, "fmi3SetBinary", "this FMU declares no Binary variable");
    return fmi3Error;
}

/* ---- FMU states: the core's ------------------------------------------------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *state)
{
    Side *s = side_for(c, "fmi3GetFMUState");
    if (!s) return fmi3Error;
    if (s->freed) s = NULL; /* the core reports the call */
    fmi2Status st = fmi2GetFMUstate(c, (fmi2FMUstate *)state);
    if (s && state && st <= fmi2Warning) {  /* the state's time, for time after it is set again */
        int free_at = -1, k;
        for (k = 0; k < 64 && s->taken[k].state != *state; k++)
            if (free_at < 0 && !s->taken[k].state) free_at = k;
        if (k == 64) k = free_at >= 0 ? free_at : 0;
        s->taken[k].state = *state;
        s->taken[k].time = s->time;
    }
    return (fmi3Status)st;
}
fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state)
{
    Side *s = side_for(c, "fmi3SetFMUState");
    if (!s) return fmi3Error;
    if (s->freed) s = NULL; /* the core reports the call */
    fmi2Status st = fmi2SetFMUstate(c, state);
    if (s && st <= fmi2Warning) {
        int k = 0;
        while (k < 64 && (!state || s->taken[k].state != state)) k++;
        s->time_known = k < 64;
        if (k < 64) s->time = s->taken[k].time;
    }
    return (fmi3Status)st;
}
fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *state)
{
    Side *s = side_for(c, "fmi3FreeFMUState");
    if (!s) return fmi3Error;
    if (s->freed) s = NULL; /* the core reports the call */
    fmi3FMUState was = state ? *state : NULL;
    fmi2Status st = fmi2FreeFMUstate(c, (fmi2FMUstate *)state);
    for (int k = 0; s && was && st <= fmi2Warning && k < 64; k++)
        if (s->taken[k].state == was) s->taken[k].state = NULL;
    return (fmi3Status)st;
}
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t *size)
{
    if (!known(c, "fmi3SerializedFMUStateSize")) return fmi3Error;
    return (fmi3Status)fmi2SerializedFMUstateSize(c, state, size);
}
fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte bytes[], size_t size)
{
    if (!known(c, "fmi3SerializeFMUState")) return fmi3Error;
    return (fmi3Status)fmi2SerializeFMUstate(c, state, (fmi2Byte *)bytes, size);
}
fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte bytes[], size_t size, fmi3FMUState *state)
{
    Side *s = side_for(c, "fmi3DeserializeFMUState");
    if (!s) return fmi3Error;
    if (s->freed) s = NULL; /* the core reports the call */
    fmi2Status st = fmi2DeSerializeFMUstate(c, (const fmi2Byte *)bytes, size, (fmi2FMUstate *)state);
    /* the bytes' time is not known here, whatever handle now holds them */
    for (int k = 0; s && state && st <= fmi2Warning && k < 64; k++)
        if (s->taken[k].state == *state) s->taken[k].state = NULL;
    return (fmi3Status)st;
}

/* ---- what this FMU does not offer ------------------------------------------------------------- */

#define UNSUPPORTED(FN, ARGS, WHY)                                                                             \
    fmi3Status FN ARGS                                                                                         \
    {                                                                                                          \
        refuse(c, #FN, WHY);                                                                                   \
        return fmi3Error;                                                                                      \
    }
#define NO_EVENTS "this FMU has no event mode, clocks or model exchange"
UNSUPPORTED(fmi3EnterEventMode, (fmi3Instance c), NO_EVENTS)
UNSUPPORTED(fmi3GetClock, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Clock v[]), NO_EVENTS)
UNSUPPORTED(fmi3SetClock, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Clock v[]), NO_EVENTS)
UNSUPPORTED(fmi3GetNumberOfVariableDependencies, (fmi3Instance c, fmi3ValueReference vr, size_t *n),
            "the dependencies are in the model description's ModelStructure")
UNSUPPORTED(fmi3GetVariableDependencies,
            (fmi3Instance c, fmi3ValueReference dependent, size_t elements[], fmi3ValueReference independents[],
             size_t independent_elements[], fmi3DependencyKind kinds[], size_t n),
            "the dependencies are in the model description's ModelStructure")
UNSUPPORTED(fmi3GetDirectionalDerivative,
            (fmi3Instance c, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[], size_t nk,
             const fmi3Float64 seed[], size_t ns, fmi3Float64 sens[], size_t nsens),
            "this FMU provides no directional derivatives")
UNSUPPORTED(fmi3GetAdjointDerivative,
            (fmi3Instance c, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[], size_t nk,
             const fmi3Float64 seed[], size_t ns, fmi3Float64 sens[], size_t nsens),
            "this FMU provides no adjoint derivatives")
UNSUPPORTED(fmi3EnterConfigurationMode, (fmi3Instance c), "this FMU has no structural parameters")
UNSUPPORTED(fmi3ExitConfigurationMode, (fmi3Instance c), "this FMU has no structural parameters")
UNSUPPORTED(fmi3GetIntervalDecimal,
            (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], fmi3IntervalQualifier q[]),
            NO_EVENTS)
UNSUPPORTED(fmi3GetIntervalFraction,
            (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 cnt[], fmi3UInt64 res[],
             fmi3IntervalQualifier q[]),
            NO_EVENTS)
UNSUPPORTED(fmi3GetShiftDecimal, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[]), NO_EVENTS)
UNSUPPORTED(fmi3GetShiftFraction,
            (fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3UInt64 cnt[], fmi3UInt64 res[]), NO_EVENTS)
UNSUPPORTED(fmi3SetIntervalDecimal, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[]),
            NO_EVENTS)
UNSUPPORTED(fmi3SetIntervalFraction,
            (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 cnt[], const fmi3UInt64 res[]),
            NO_EVENTS)
UNSUPPORTED(fmi3SetShiftDecimal, (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[]),
            NO_EVENTS)
UNSUPPORTED(fmi3SetShiftFraction,
            (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 cnt[], const fmi3UInt64 res[]),
            NO_EVENTS)
UNSUPPORTED(fmi3EvaluateDiscreteStates, (fmi3Instance c), NO_EVENTS)
UNSUPPORTED(fmi3UpdateDiscreteStates,
            (fmi3Instance c, fmi3Boolean *a, fmi3Boolean *b, fmi3Boolean *d, fmi3Boolean *e, fmi3Boolean *f,
             fmi3Float64 *g),
            NO_EVENTS)
UNSUPPORTED(fmi3EnterContinuousTimeMode, (fmi3Instance c), NO_EVENTS)
UNSUPPORTED(fmi3CompletedIntegratorStep, (fmi3Instance c, fmi3Boolean no_set, fmi3Boolean *a, fmi3Boolean *b),
            NO_EVENTS)
UNSUPPORTED(fmi3SetTime, (fmi3Instance c, fmi3Float64 t), NO_EVENTS)
UNSUPPORTED(fmi3SetContinuousStates, (fmi3Instance c, const fmi3Float64 x[], size_t n), NO_EVENTS)
UNSUPPORTED(fmi3GetContinuousStateDerivatives, (fmi3Instance c, fmi3Float64 d[], size_t n), NO_EVENTS)
UNSUPPORTED(fmi3GetEventIndicators, (fmi3Instance c, fmi3Float64 e[], size_t n), NO_EVENTS)
UNSUPPORTED(fmi3GetContinuousStates, (fmi3Instance c, fmi3Float64 x[], size_t n), NO_EVENTS)
UNSUPPORTED(fmi3GetNominalsOfContinuousStates, (fmi3Instance c, fmi3Float64 x[], size_t n), NO_EVENTS)
UNSUPPORTED(fmi3GetNumberOfEventIndicators, (fmi3Instance c, size_t *n), NO_EVENTS)
UNSUPPORTED(fmi3GetNumberOfContinuousStates, (fmi3Instance c, size_t *n), NO_EVENTS)
UNSUPPORTED(fmi3EnterStepMode, (fmi3Instance c), NO_EVENTS)
UNSUPPORTED(fmi3GetOutputDerivatives,
            (fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Int32 o[], fmi3Float64 v[], size_t nv),
            "this FMU provides no output derivatives")
UNSUPPORTED(fmi3ActivateModelPartition, (fmi3Instance c, fmi3ValueReference vr, fmi3Float64 t), NO_EVENTS)
