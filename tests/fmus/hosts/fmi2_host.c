/* A plain FMI 2.0 co-simulation host in C, with no Python in it, for the tests.
 *
 * It reads a script (one command a line, from the file named on the command line) and prints one
 * line per call: "<command> <slot> <fmi2Status>" (or "null"/"ok"), and every message the FMU logs as
 * "LOG <instance> <status> <category> <message>". Run with an empty environment, it shows what a
 * C/C++ tool sees: whether the FMU loads, steps, reports its errors, and lets the process exit 0.
 *
 * Commands (slot: 0-15; sslot: an FMU-state slot 0-15):
 *   load SLOT DIR ID              dlopen DIR/binaries/linux64/ID.so
 *   unload SLOT                   dlclose it
 *   inst SLOT NAME GUID LOGGING   fmi2Instantiate (resources of DIR)
 *   setup SLOT T0 | setupto SLOT T0 STOP | enter SLOT | exit SLOT | term SLOT | reset SLOT | free SLOT
 *   setr SLOT VR VALUE | seti SLOT VR VALUE | getr SLOT VR
 *   sets SLOT VR TEXT             fmi2SetString of TEXT's bytes (NULL: a NULL pointer)
 *   step SLOT T H
 *   run SLOT T0 H N CSV VR...     N steps from T0, writing time and the VRs after each to CSV
 *   getstate SLOT SSLOT | setstate SLOT SSLOT | freestate SLOT SSLOT
 *   serialize SLOT SSLOT          size, serialize, deserialize into the same state slot
 *   debug SLOT ON [CATEGORY...]   fmi2SetDebugLogging
 *   insturi SLOT NAME GUID LOGGING URI...  fmi2Instantiate with the rest of the line as the resource
 *                                 location (NULL: a NULL pointer; %xx escapes are passed as written)
 *   save SLOT SSLOT FILE          size and serialize the state into FILE
 *   restore SLOT SSLOT FILE       deserialize FILE's bytes into the state slot (a new state)
 *   serbuf SLOT SSLOT SIZE        serialize into a buffer of SIZE bytes (guarded by a canary after it)
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

typedef struct {
    void *lib;
    char dir[4096];
    fmi2Component c;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2SetStringTYPE *set_string;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    fmi2GetFMUstateTYPE *get_state;
    fmi2SetFMUstateTYPE *set_state;
    fmi2FreeFMUstateTYPE *free_state;
    fmi2SerializedFMUstateSizeTYPE *state_size;
    fmi2SerializeFMUstateTYPE *serialize;
    fmi2DeSerializeFMUstateTYPE *deserialize;
    fmi2SetDebugLoggingTYPE *debug_logging;
} Slot;

static Slot slots[16];
static fmi2FMUstate states[16];

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String fmt, ...)
{
    (void)env;
    char message[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    for (char *p = message; *p; p++)
        if (*p == '\n') *p = ' ';
    printf("LOG %s %d %s %s\n", name ? name : "(null)", (int)status, category ? category : "(null)", message);
    fflush(stdout);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static void *sym(Slot *s, const char *name)
{
    void *p = dlsym(s->lib, name);
    if (!p) printf("MISSING %s\n", name);
    return p;
}

static int load(Slot *s, const char *dir, const char *id)
{
    char path[8192];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    snprintf(s->dir, sizeof s->dir, "%s", dir);
    s->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!s->lib) {
        printf("load failed: %s\n", dlerror());
        return -1;
    }
    *(void **)&s->instantiate = sym(s, "fmi2Instantiate");
    *(void **)&s->free_instance = sym(s, "fmi2FreeInstance");
    *(void **)&s->setup = sym(s, "fmi2SetupExperiment");
    *(void **)&s->enter = sym(s, "fmi2EnterInitializationMode");
    *(void **)&s->exit_init = sym(s, "fmi2ExitInitializationMode");
    *(void **)&s->terminate = sym(s, "fmi2Terminate");
    *(void **)&s->reset = sym(s, "fmi2Reset");
    *(void **)&s->set_real = sym(s, "fmi2SetReal");
    *(void **)&s->set_integer = sym(s, "fmi2SetInteger");
    *(void **)&s->set_string = sym(s, "fmi2SetString");
    *(void **)&s->get_real = sym(s, "fmi2GetReal");
    *(void **)&s->do_step = sym(s, "fmi2DoStep");
    *(void **)&s->get_state = sym(s, "fmi2GetFMUstate");
    *(void **)&s->set_state = sym(s, "fmi2SetFMUstate");
    *(void **)&s->free_state = sym(s, "fmi2FreeFMUstate");
    *(void **)&s->state_size = sym(s, "fmi2SerializedFMUstateSize");
    *(void **)&s->serialize = sym(s, "fmi2SerializeFMUstate");
    *(void **)&s->deserialize = sym(s, "fmi2DeSerializeFMUstate");
    *(void **)&s->debug_logging = sym(s, "fmi2SetDebugLogging");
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

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: fmi2_host SCRIPT\n");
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
            printf("load %d ok\n", k);
        } else if (!strcmp(cmd, "unload")) {
            say(cmd, k, dlclose(s->lib));
        } else if (!strcmp(cmd, "inst")) {
            char *name = arg(&save, cmd), *guid = arg(&save, cmd);
            int logging = atoi(arg(&save, cmd));
            char uri[8300];
            snprintf(uri, sizeof uri, "file://%s/resources", s->dir);
            s->c = s->instantiate(name, fmi2CoSimulation, guid, uri, &callbacks, fmi2False, logging);
            printf("inst %d %s\n", k, s->c ? "ok" : "null");
        } else if (!strcmp(cmd, "insturi")) {
            char *name = arg(&save, cmd), *guid = arg(&save, cmd);
            int logging = atoi(arg(&save, cmd));
            char *uri = save && *save ? save : "";
            s->c = s->instantiate(name, fmi2CoSimulation, guid, strcmp(uri, "NULL") ? uri : NULL, &callbacks,
                                  fmi2False, logging);
            printf("insturi %d %s\n", k, s->c ? "ok" : "null");
        } else if (!strcmp(cmd, "save") || !strcmp(cmd, "restore")) {
            int j = atoi(arg(&save, cmd)) & 15;
            char *file = arg(&save, cmd);
            int st;
            size_t size = 0;
            if (cmd[0] == 's') {
                st = s->state_size(s->c, states[j], &size);
                fmi2Byte *bytes = malloc(size ? size : 1);
                if (st == fmi2OK) st = s->serialize(s->c, states[j], bytes, size);
                FILE *f = fopen(file, "wb");
                if (st == fmi2OK && f) fwrite(bytes, 1, size, f);
                if (f) fclose(f);
                free(bytes);
            } else {
                FILE *f = fopen(file, "rb");
                fmi2Byte *bytes = malloc(1 << 24);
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
            int st = s->serialize(s->c, states[j], (fmi2Byte *)bytes, size);
            int intact = 1;
            for (size_t q = size; q < size + 64; q++) intact &= bytes[q] == 0xAB;
            free(bytes);
            printf("serbuf %d %d %s\n", k, st, intact ? "intact" : "overrun");
        } else if (!strcmp(cmd, "setup")) {
            say(cmd, k, s->setup(s->c, fmi2False, 0.0, atof(arg(&save, cmd)), fmi2False, 0.0));
        } else if (!strcmp(cmd, "setupto")) {
            double start = atof(arg(&save, cmd)), stop = atof(arg(&save, cmd));
            say(cmd, k, s->setup(s->c, fmi2False, 0.0, start, fmi2True, stop));
        } else if (!strcmp(cmd, "enter")) {
            say(cmd, k, s->enter(s->c));
        } else if (!strcmp(cmd, "exit")) {
            say(cmd, k, s->exit_init(s->c));
        } else if (!strcmp(cmd, "term")) {
            say(cmd, k, s->terminate(s->c));
        } else if (!strcmp(cmd, "reset")) {
            say(cmd, k, s->reset(s->c));
        } else if (!strcmp(cmd, "free")) {
            s->free_instance(s->c);
            printf("free %d ok\n", k);
        } else if (!strcmp(cmd, "setr") || !strcmp(cmd, "seti")) {
            fmi2ValueReference vr = (fmi2ValueReference)atol(arg(&save, cmd));
            char *value = arg(&save, cmd);
            if (cmd[3] == 'r') {
                fmi2Real x = atof(value);
                say(cmd, k, s->set_real(s->c, &vr, 1, &x));
            } else {
                fmi2Integer x = atoi(value);
                say(cmd, k, s->set_integer(s->c, &vr, 1, &x));
            }
        } else if (!strcmp(cmd, "sets")) {
            fmi2ValueReference vr = (fmi2ValueReference)atol(arg(&save, cmd));
            char *value = arg(&save, cmd);
            fmi2String text = strcmp(value, "NULL") ? value : NULL;
            say(cmd, k, s->set_string(s->c, &vr, 1, &text));
        } else if (!strcmp(cmd, "getr")) {
            fmi2ValueReference vr = (fmi2ValueReference)atol(arg(&save, cmd));
            fmi2Real x = 0.0;
            int st = s->get_real(s->c, &vr, 1, &x);
            printf("getr %d %d %.17g\n", k, st, x);
        } else if (!strcmp(cmd, "step")) {
            double t = atof(arg(&save, cmd)), h = atof(arg(&save, cmd));
            say(cmd, k, s->do_step(s->c, t, h, fmi2True));
        } else if (!strcmp(cmd, "run")) {
            double t0 = atof(arg(&save, cmd)), h = atof(arg(&save, cmd));
            long n = atol(arg(&save, cmd));
            FILE *csv = fopen(arg(&save, cmd), "w");
            fmi2ValueReference vrs[256];
            size_t nvr = 0;
            for (char *v; nvr < 256 && (v = strtok_r(NULL, " ", &save));) vrs[nvr++] = (fmi2ValueReference)atol(v);
            fmi2Real values[256];
            int st = fmi2OK;
            for (long i = 0; i < n && st <= fmi2Warning; i++) {
                /* communication points t0 + n h, each step the difference of two (as fmpy does) */
                double t = t0 + (double)i * h, next = t0 + (double)(i + 1) * h;
                st = s->do_step(s->c, t, next - t, fmi2True);
                if (st > fmi2Warning) break;
                st = s->get_real(s->c, vrs, nvr, values);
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
            fmi2FMUstate copy = states[j]; /* keep the stale pointer, as a careless host would */
            say(cmd, k, s->free_state(s->c, &copy));
        } else if (!strcmp(cmd, "serialize")) {
            int j = atoi(arg(&save, cmd)) & 15;
            size_t size = 0;
            int st = s->state_size(s->c, states[j], &size);
            fmi2Byte *bytes = malloc(size ? size : 1);
            if (st == fmi2OK) st = s->serialize(s->c, states[j], bytes, size);
            if (st == fmi2OK) st = s->deserialize(s->c, bytes, size, &states[j]);
            free(bytes);
            printf("serialize %d %d %zu\n", k, st, size);
        } else if (!strcmp(cmd, "debug")) {
            int on = atoi(arg(&save, cmd));
            fmi2String cats[16];
            size_t n = 0;
            for (char *v; n < 16 && (v = strtok_r(NULL, " ", &save));) cats[n++] = v;
            say(cmd, k, s->debug_logging(s->c, on, n, cats));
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
