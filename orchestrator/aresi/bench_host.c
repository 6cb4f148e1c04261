/* The benchmark's C host: what a C/C++ tool (a Simulink S-function, a plant-model host) does with one
 * FMU, and no Python master in the process. `aresi bench` compiles it and runs the system FMU
 * (AresISystem.fmu, the five role FMUs inside fmu-manipulation-toolbox's container) for the nominal
 * ascent: instantiate, initialize, then at each step fmi2DoStep and one fmi2GetReal of the outputs a
 * host records. It prints one JSON line: the steps taken, the seconds of the step loop and of the
 * whole run (from dlopen on), and the last values read.
 *
 * usage: bench_host UNPACKED_FMU_DIR MODEL_IDENTIFIER GUID STEPS STEP_SIZE VR...
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#define MAX_VRS 512

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Errors and warnings to stderr, as a host shows them; the message is a format with no arguments. */
static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    if (status != fmi2OK) fprintf(stderr, "%s [%d] %s: %s\n", instance ? instance : "", (int)status,
                                  category ? category : "", message ? message : "");
}

static void *need(void *lib, const char *name)
{
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "bench_host: the FMU's library lacks %s\n", name);
        exit(3);
    }
    return p;
}

static int check(fmi2Status st, const char *call)
{
    if (st > fmi2Warning) {
        fprintf(stderr, "bench_host: %s returned status %d\n", call, (int)st);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 6) {
        fprintf(stderr, "usage: %s UNPACKED_FMU_DIR MODEL_IDENTIFIER GUID STEPS STEP_SIZE VR...\n", argv[0]);
        return 2;
    }
    double start = now();
    const char *dir = argv[1], *id = argv[2], *guid = argv[3];
    long steps = atol(argv[4]);
    double h = atof(argv[5]);
    size_t nvr = 0;
    fmi2ValueReference vrs[MAX_VRS];
    for (int k = 6; k < argc && nvr < MAX_VRS; k++) vrs[nvr++] = (fmi2ValueReference)strtoul(argv[k], NULL, 10);

    char path[8192], uri[8300];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", dir, id);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "bench_host: cannot load %s: %s\n", path, dlerror());
        return 3;
    }
    fmi2InstantiateTYPE *instantiate = (fmi2InstantiateTYPE *)need(lib, "fmi2Instantiate");
    fmi2SetupExperimentTYPE *setup = (fmi2SetupExperimentTYPE *)need(lib, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter = (fmi2EnterInitializationModeTYPE *)need(lib, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *exit_init = (fmi2ExitInitializationModeTYPE *)need(lib, "fmi2ExitInitializationMode");
    fmi2DoStepTYPE *do_step = (fmi2DoStepTYPE *)need(lib, "fmi2DoStep");
    fmi2GetRealTYPE *get_real = (fmi2GetRealTYPE *)need(lib, "fmi2GetReal");
    fmi2TerminateTYPE *terminate = (fmi2TerminateTYPE *)need(lib, "fmi2Terminate");
    fmi2FreeInstanceTYPE *free_instance = (fmi2FreeInstanceTYPE *)need(lib, "fmi2FreeInstance");

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    snprintf(uri, sizeof uri, "file://%s/resources", dir);
    fmi2Component c = instantiate("bench", fmi2CoSimulation, guid, uri, &callbacks, fmi2False, fmi2False);
    if (!c) {
        fprintf(stderr, "bench_host: fmi2Instantiate returned NULL\n");
        return 1;
    }
    if (check(setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment") ||
        check(enter(c), "fmi2EnterInitializationMode") || check(exit_init(c), "fmi2ExitInitializationMode"))
        return 1;
    fmi2Real values[MAX_VRS];
    double loop = now();
    long done = 0;
    for (; done < steps; done++) {
        /* communication points n h, each step the difference of two (as fmpy and our master step) */
        double t = (double)done * h, next = (double)(done + 1) * h;
        if (check(do_step(c, t, next - t, fmi2True), "fmi2DoStep")) break;
        if (nvr && check(get_real(c, vrs, nvr, values), "fmi2GetReal")) break;
    }
    double loop_s = now() - loop;
    int failed = done < steps;
    if (!failed) failed = check(terminate(c), "fmi2Terminate");
    free_instance(c);
    printf("{\"steps\": %ld, \"loop_s\": %.6f, \"total_s\": %.6f, \"last\": [", done, loop_s, now() - start);
    for (size_t k = 0; k < nvr; k++) printf("%s%.17g", k ? ", " : "", values[k]);
    printf("]}\n");
    return failed;
}
