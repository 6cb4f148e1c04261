/* A plain FMI 3.0 co-simulation host in C, with no Python in it, for the tests: fmi2_host.c's script
 * language for FMI 3.0's calls, so that every case the FMI 2.0 host tries runs on the FMI 3.0 twins.
 *
 * It prints one line per call, "<command> <slot> <fmi3Status>" (or "null"/"ok"), and every message
 * the FMU logs as "LOG <instance> <status> <category> <message>": FMI 3.0 passes no instance name to
 * logMessage, so the host gives each instance its slot as instanceEnvironment and prints the name it
 * instantiated the slot with.
 *
 * Commands (slot: 0-15; sslot: an FMU-state slot 0-15), as fmi2_host.c's where they share a name:
 *   load SLOT DIR ID                 dlopen DIR/binaries/x86_64-linux/ID.so
 *   unload SLOT                      dlclose it
 *   inst SLOT NAME TOKEN LOGGING     fmi3InstantiateCoSimulation (resources of DIR)
 *   instpath SLOT NAME TOKEN LOGGING PATH...  the same with the rest of the line as the resource path
 *                                    (NULL: a NULL pointer)
 *   instevent SLOT NAME TOKEN        the same as inst with eventModeUsed true
 *   setup SLOT T0 | setupto SLOT T0 STOP   keep the start (and stop) time for the next enter: FMI 3.0
 *                                    has no fmi2SetupExperiment, fmi3EnterInitializationMode takes them
 *   enter SLOT [T0] | exit SLOT | term SLOT | reset SLOT | free SLOT
 *   setr SLOT VR VALUE | getr SLOT VR    fmi3SetFloat64 / fmi3GetFloat64 of one value (VALUE nan: NaN)
 *   seti SLOT VR VALUE | geti SLOT VR    fmi3SetInt32 / fmi3GetInt32
 *   sets SLOT VR TEXT                fmi3SetString of TEXT's bytes (NULL: a NULL pointer)
 *   getr2 SLOT VR                    fmi3GetFloat64 of one value reference with nValues 2 (an array)
 *   getu8 SLOT VR                    fmi3GetUInt8 (a type the FMU has no variable of)
 *   step SLOT T H                    prints the status, eventHandlingNeeded, terminateSimulation,
 *                                    earlyReturn and lastSuccessfulTime
 *   stepnull SLOT T H                fmi3DoStep with NULL out-arguments
 *   run SLOT T0 H N CSV VR...        N steps from T0, writing time and the VRs after each to CSV
 *   getstate SLOT SSLOT | setstate SLOT SSLOT | freestate SLOT SSLOT
 *   serialize SLOT SSLOT             size, serialize, deserialize into the same state slot
 *   save SLOT SSLOT FILE | restore SLOT SSLOT FILE | serbuf SLOT SSLOT SIZE   as in fmi2_host.c
 *   debug SLOT ON [CATEGORY...]      fmi3SetDebugLogging
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

typedef struct {
    void *lib;
    char dir[4096];
    char name[512];
    double start, stop;
    int stop_defined;
    fmi3Instance c;
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3TerminateTYPE *terminate;
    fmi3ResetTYPE *reset;
    fmi3SetFloat64TYPE *set_f64;
    fmi3GetFloat64TYPE *get_f64;
    fmi3SetInt32TYPE *set_i32;
    fmi3GetInt32TYPE *get_i32;
    fmi3SetStringTYPE *set_string;
    fmi3GetUInt8TYPE *get_u8;
    fmi3DoStepTYPE *do_step;
    fmi3GetFMUStateTYPE *get_state;
    fmi3SetFMUStateTYPE *set_state;
    fmi3FreeFMUStateTYPE *free_state;
    fmi3SerializedFMUStateSizeTYPE *state_size;
    fmi3SerializeFMUStateTYPE *serialize;
    fmi3DeserializeFMUStateTYPE *deserialize;
    fmi3SetDebugLoggingTYPE *debug_logging;
    fmi3GetVersionTYPE *version;
} Slot;

static Slot slots[16];
static fmi3FMUState states[16];

static void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    const Slot *s = (const Slot *)env;
    char text[8192];
    snprintf(text, sizeof text, "%s", message ? message : "(null)");
    for (char *p = text; *p; p++)
        if (*p == '\n') *p = ' ';
    printf("LOG %s %d %s %s\n", s ? s->name : "(null)", (int)status, category ? category : "(null)", text);
    fflush(stdout);
}

static void *sym(Slot *s, const char *name)
{
    void *p = dlsym(s->lib, name);
    if (!p) printf("MISSING %s\n", name);
    return p;
}

static int load(Slot *s, const char *dir, const char *id)
{
    char path[8192];
    snprintf(path, sizeof path, "%s/binaries/x86_64-linux/%s.so", dir, id);
    snprintf(s->dir, sizeof s->dir, "%s", dir);
    s->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!s->lib) {
        printf("load failed: %s\n", dlerror());
        return -1;
    }
    *(void **)&s->instantiate = sym(s, "fmi3InstantiateCoSimulation");
    *(void **)&s->free_instance = sym(s, "fmi3FreeInstance");
    *(void **)&s->enter = sym(s, "fmi3EnterInitializationMode");
    *(void **)&s->exit_init = sym(s, "fmi3ExitInitializationMode");
    *(void **)&s->terminate = sym(s, "fmi3Terminate");
    *(void **)&s->reset = sym(s, "fmi3Reset");
    *(void **)&s->set_f64 = sym(s, "fmi3SetFloat64");
    *(void **)&s->get_f64 = sym(s, "fmi3GetFloat64");
    *(void **)&s->set_i32 = sym(s, "fmi3SetInt32");
    *(void **)&s->get_i32 = sym(s, "fmi3GetInt32");
    *(void **)&s->set_string = sym(s, "fmi3SetString");
    *(void **)&s->get_u8 = sym(s, "fmi3GetUInt8");
    *(void **)&s->do_step = sym(s, "fmi3DoStep");
    *(void **)&s->get_state = sym(s, "fmi3GetFMUState");
    *(void **)&s->set_state = sym(s, "fmi3SetFMUState");
    *(void **)&s->free_state = sym(s, "fmi3FreeFMUState");
    *(void **)&s->state_size = sym(s, "fmi3SerializedFMUStateSize");
    *(void **)&s->serialize = sym(s, "fmi3SerializeFMUState");
    *(void **)&s->deserialize = sym(s, "fmi3DeserializeFMUState");
    *(void **)&s->debug_logging = sym(s, "fmi3SetDebugLogging");
    *(void **)&s->version = sym(s, "fmi3GetVersion");
    return 0;
}

/* The next word of the command, or exit 2: a script error is the test's, not the FMU's. */
static char *arg(char **save, const char *cmd)
{
    char *word = strtok_r(NULL, " ", save);
    if (!word) {
        printf("script error: %s lacks an argument\n", cmd);
        exit(2);
    }
    return word;
}

static void say(const char *cmd, int slot, int status)
{
    printf("%s %d %d\n", cmd, slot, status);
    fflush(stdout);
}

static void instantiate(Slot *s, const char *cmd, int k, const char *name, const char *token, int logging,
                        const char *resources, int event_mode)
{
    snprintf(s->name, sizeof s->name, "%s", name);
    s->start = 0.0, s->stop = 0.0, s->stop_defined = 0;
    s->c = s->instantiate(name, token, resources, fmi3False, logging ? fmi3True : fmi3False,
                          event_mode ? fmi3True : fmi3False, fmi3False, NULL, 0, s, log_message, NULL);
    printf("%s %d %s\n", cmd, k, s->c ? "ok" : "null");
    fflush(stdout);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: fmi3_host SCRIPT\n");
        return 2;
    }
    FILE *script = fopen(argv[1], "r");
    if (!script) {
        perror(argv[1]);
        return 2;
    }
    char line[16384];
    while (fgets(line, sizeof line, script)) {
        line[strcspn(line, "\r\n")] = '\0';
        char *save = NULL;
        char *cmd = strtok_r(line, " ", &save);
        if (!cmd || cmd[0] == '#') continue;
        if (!strcmp(cmd, "mark")) { /* "mark TEXT": a case of a batch begins, holding no FMU state yet */
            memset(states, 0, sizeof states);
            printf("MARK %s\n", save && *save ? save : "");
            fflush(stdout);
            continue;
        }
        int k = atoi(arg(&save, cmd));
        Slot *s = &slots[k & 15];
        if (strcmp(cmd, "load") != 0 && !s->lib) {
            printf("script error: slot %d has no FMU loaded\n", k);
            return 2;
        }
        if (!strcmp(cmd, "load")) {
            char *dir = arg(&save, cmd), *id = arg(&save, cmd);
            if (load(s, dir, id) != 0) return 3;
            printf("load %d ok %s\n", k, s->version ? s->version() : "?");
        } else if (!strcmp(cmd, "unload")) {
            say(cmd, k, dlclose(s->lib));
        } else if (!strcmp(cmd, "inst") || !strcmp(cmd, "instevent")) {
            char *name = arg(&save, cmd), *token = arg(&save, cmd);
            int event = !strcmp(cmd, "instevent");
            int logging = event ? 0 : atoi(arg(&save, cmd));
            char resources[8300];
            snprintf(resources, sizeof resources, "%s/resources/", s->dir);
            instantiate(s, cmd, k, name, token, logging, resources, event);
        } else if (!strcmp(cmd, "instpath")) {
            char *name = arg(&save, cmd), *token = arg(&save, cmd);
            int logging = atoi(arg(&save, cmd));
            char *path = save && *save ? save : "";
            instantiate(s, cmd, k, name, token, logging, strcmp(path, "NULL") ? path : NULL, 0);
        } else if (!strcmp(cmd, "setup")) {
            s->start = atof(arg(&save, cmd)), s->stop_defined = 0;
            printf("setup %d kept\n", k);
        } else if (!strcmp(cmd, "setupto")) {
            s->start = atof(arg(&save, cmd)), s->stop = atof(arg(&save, cmd)), s->stop_defined = 1;
            printf("setupto %d kept\n", k);
        } else if (!strcmp(cmd, "enter")) {
            char *t0 = strtok_r(NULL, " ", &save);
            if (t0) s->start = atof(t0);
            say(cmd, k, s->enter(s->c, fmi3False, 0.0, s->start, s->stop_defined ? fmi3True : fmi3False, s->stop));
        } else if (!strcmp(cmd, "exit")) {
            say(cmd, k, s->exit_init(s->c));
        } else if (!strcmp(cmd, "term")) {
            say(cmd, k, s->terminate(s->c));
        } else if (!strcmp(cmd, "reset")) {
            say(cmd, k, s->reset(s->c));
        } else if (!strcmp(cmd, "free")) {
            s->free_instance(s->c);
            printf("free %d ok\n", k);
        } else if (!strcmp(cmd, "setr")) {
            fmi3ValueReference vr = (fmi3ValueReference)atol(arg(&save, cmd));
            char *text = arg(&save, cmd);
            fmi3Float64 x = !strcmp(text, "nan") ? NAN : atof(text);
            say(cmd, k, s->set_f64(s->c, &vr, 1, &x, 1));
        } else if (!strcmp(cmd, "getr") || !strcmp(cmd, "getr2")) {
            fmi3ValueReference vr = (fmi3ValueReference)atol(arg(&save, cmd));
            fmi3Float64 x[2] = {0.0, 0.0};
            int st = s->get_f64(s->c, &vr, 1, x, cmd[4] == '2' ? 2 : 1);
            printf("%s %d %d %.17g\n", cmd, k, st, x[0]);
        } else if (!strcmp(cmd, "seti")) {
            fmi3ValueReference vr = (fmi3ValueReference)atol(arg(&save, cmd));
            fmi3Int32 x = atoi(arg(&save, cmd));
            say(cmd, k, s->set_i32(s->c, &vr, 1, &x, 1));
        } else if (!strcmp(cmd, "geti")) {
            fmi3ValueReference vr = (fmi3ValueReference)atol(arg(&save, cmd));
            fmi3Int32 x = 0;
            int st = s->get_i32(s->c, &vr, 1, &x, 1);
            printf("geti %d %d %d\n", k, st, (int)x);
        } else if (!strcmp(cmd, "sets")) {
            fmi3ValueReference vr = (fmi3ValueReference)atol(arg(&save, cmd));
            char *value = arg(&save, cmd);
            fmi3String text = strcmp(value, "NULL") ? value : NULL;
            say(cmd, k, s->set_string(s->c, &vr, 1, &text, 1));
        } else if (!strcmp(cmd, "getu8")) {
            fmi3ValueReference vr = (fmi3ValueReference)atol(arg(&save, cmd));
            fmi3UInt8 x = 0;
            say(cmd, k, s->get_u8(s->c, &vr, 1, &x, 1));
        } else if (!strcmp(cmd, "step") || !strcmp(cmd, "stepnull")) {
            double t = atof(arg(&save, cmd)), h = atof(arg(&save, cmd));
            fmi3Boolean event = 0, terminate = 0, early = 0;
            fmi3Float64 last = -1.0;
            int st = cmd[4] == 'n' ? s->do_step(s->c, t, h, fmi3True, NULL, NULL, NULL, NULL)
                                   : s->do_step(s->c, t, h, fmi3True, &event, &terminate, &early, &last);
            printf("%s %d %d %d %d %d %.17g\n", cmd, k, st, (int)event, (int)terminate, (int)early, last);
            fflush(stdout);
        } else if (!strcmp(cmd, "run")) {
            double t0 = atof(arg(&save, cmd)), h = atof(arg(&save, cmd));
            long n = atol(arg(&save, cmd));
            FILE *csv = fopen(arg(&save, cmd), "w");
            fmi3ValueReference vrs[256];
            size_t nvr = 0;
            for (char *v; nvr < 256 && (v = strtok_r(NULL, " ", &save));) vrs[nvr++] = (fmi3ValueReference)atol(v);
            fmi3Float64 values[256];
            int st = fmi3OK;
            for (long i = 0; i < n && st <= fmi3Warning; i++) {
                /* communication points t0 + n h, each step the difference of two (as fmpy does) */
                double t = t0 + (double)i * h, next = t0 + (double)(i + 1) * h;
                fmi3Boolean event, terminate, early;
                fmi3Float64 last;
                st = s->do_step(s->c, t, next - t, fmi3True, &event, &terminate, &early, &last);
                if (st > fmi3Warning) break;
                st = s->get_f64(s->c, vrs, nvr, values, nvr);
                fprintf(csv, "%.17g", next);
                for (size_t j = 0; j < nvr; j++) fprintf(csv, ",%.17g", values[j]);
                fputc('\n', csv);
            }
            fclose(csv);
            say(cmd, k, st);
        } else if (!strcmp(cmd, "getstate")) {
            int j = atoi(arg(&save, cmd)) & 15;
            say(cmd, k, s->get_state(s->c, &states[j]));
        } else if (!strcmp(cmd, "setstate")) {
            int j = atoi(arg(&save, cmd)) & 15;
            say(cmd, k, s->set_state(s->c, states[j]));
        } else if (!strcmp(cmd, "freestate")) {
            int j = atoi(arg(&save, cmd)) & 15;
            fmi3FMUState copy = states[j]; /* keep the stale pointer, as a careless host would */
            say(cmd, k, s->free_state(s->c, &copy));
        } else if (!strcmp(cmd, "serialize")) {
            int j = atoi(arg(&save, cmd)) & 15;
            size_t size = 0;
            int st = s->state_size(s->c, states[j], &size);
            fmi3Byte *bytes = malloc(size ? size : 1);
            if (st == fmi3OK) st = s->serialize(s->c, states[j], bytes, size);
            if (st == fmi3OK) st = s->deserialize(s->c, bytes, size, &states[j]);
            free(bytes);
            printf("serialize %d %d %zu\n", k, st, size);
        } else if (!strcmp(cmd, "save") || !strcmp(cmd, "restore")) {
            int j = atoi(arg(&save, cmd)) & 15;
            char *file = arg(&save, cmd);
            int st;
            size_t size = 0;
            if (cmd[0] == 's') {
                st = s->state_size(s->c, states[j], &size);
                fmi3Byte *bytes = malloc(size ? size : 1);
                if (st == fmi3OK) st = s->serialize(s->c, states[j], bytes, size);
                FILE *f = fopen(file, "wb");
                if (st == fmi3OK && f) fwrite(bytes, 1, size, f);
                if (f) fclose(f);
                free(bytes);
            } else {
                FILE *f = fopen(file, "rb");
                fmi3Byte *bytes = malloc(1 << 24);
                size = f ? fread(bytes, 1, 1 << 24, f) : 0;
                if (f) fclose(f);
                states[j] = NULL;
                st = s->deserialize(s->c, bytes, size, &states[j]);
                free(bytes);
            }
            printf("%s %d %d %zu\n", cmd, k, st, size);
        } else if (!strcmp(cmd, "serbuf")) {
            int j = atoi(arg(&save, cmd)) & 15;
            size_t size = (size_t)atol(arg(&save, cmd));
            unsigned char *bytes = malloc(size + 64);
            memset(bytes, 0xAB, size + 64);
            int st = s->serialize(s->c, states[j], (fmi3Byte *)bytes, size);
            int intact = 1;
            for (size_t q = size; q < size + 64; q++) intact &= bytes[q] == 0xAB;
            free(bytes);
            printf("serbuf %d %d %s\n", k, st, intact ? "intact" : "overrun");
        } else if (!strcmp(cmd, "debug")) {
            int on = atoi(arg(&save, cmd));
            fmi3String cats[16];
            size_t n = 0;
            for (char *v; n < 16 && (v = strtok_r(NULL, " ", &save));) cats[n++] = v;
            say(cmd, k, s->debug_logging(s->c, on ? fmi3True : fmi3False, n, cats));
        } else {
            printf("unknown command %s\n", cmd);
            return 2;
        }
    }
    fclose(script);
    printf("END\n");
    fflush(stdout);
    return 0;
}
