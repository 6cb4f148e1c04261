/* Finding and starting CPython for an FMU whose host runs none.
 *
 * Order: the interpreter already in the process; ARESI_PYTHON (a Python executable or a libpython);
 * the interpreter recorded when the FMU was built; python3 on PATH, /usr/local/bin/python3,
 * /usr/bin/python3. A candidate other than the recorded one is asked, in a child process, for its
 * version, its libpython and whether numpy and scipy import. The chosen libpython is opened
 * RTLD_GLOBAL so that pythonfmu's library and Python's extension modules find its symbols.
 *
 * Only functions that CPython 3.11, 3.12 and 3.13 all export are called, looked up with dlsym, so
 * one loader binary serves each of them. The interpreter is started with Py_InitializeEx(0): it
 * installs no signal handlers in the host, and it ignores PYTHON* variables of the host's
 * environment (which may belong to another Python). It is never finalized: the process exits with
 * it, which avoids finalizing numpy and scipy in a host that may still hold their memory.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <wchar.h>

#include "loader.h"

#define MIN_MINOR 11
#define PROBE_TIMEOUT_MS 60000

typedef int (*int_void_fn)(void);
typedef const char *(*str_void_fn)(void);
typedef void (*init_ex_fn)(int);
typedef void (*set_wstr_fn)(const wchar_t *);
typedef wchar_t *(*decode_fn)(const char *, size_t *);
typedef void *(*ptr_void_fn)(void);
typedef int (*run_fn)(const char *);
typedef int (*gil_ensure_fn)(void);
typedef void (*gil_release_fn)(int);

typedef struct {
    const char *origin;
    char exe[LOADER_PATH];
    char lib[LOADER_PATH];
    char version[32];
} Candidate;

static int g_owned;          /* this loader started the interpreter */
static gil_ensure_fn g_gil_ensure;
static gil_release_fn g_gil_release;
static run_fn g_run;
static int_void_fn g_is_initialized;

static int is_file(const char *p)
{
    struct stat st;
    return p && *p && stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

static int parse_version(const char *s, int *major, int *minor)
{
    return s && sscanf(s, "%d.%d", major, minor) == 2 ? 0 : -1;
}

static int version_ok(const char *s)
{
    int major, minor;
    return parse_version(s, &major, &minor) == 0 && major == 3 && minor >= MIN_MINOR;
}

static int looks_like_library(const char *p)
{
    const char *base = strrchr(p, '/');
    base = base ? base + 1 : p;
    return !strncmp(base, "libpython", 9) || strstr(base, ".so") != NULL;
}

/* The probe prints three lines: version, libpython, the modules that do not import. */
static const char PROBE[] =
    "import os, sys, sysconfig\n"
    "g = sysconfig.get_config_var\n"
    "names = [n for n in (g('INSTSONAME'), g('LDLIBRARY')) if n and not n.endswith('.a')]\n"
    "dirs = [d for d in (g('LIBDIR'), os.path.join(g('LIBDIR') or '', g('MULTIARCH') or ''),\n"
    "        os.path.join(sys.base_prefix, 'lib')) if d]\n"
    "lib = next((os.path.join(d, n) for d in dirs for n in names\n"
    "            if os.path.isfile(os.path.join(d, n))), '')\n"
    "missing = []\n"
    "for m in ('numpy', 'scipy'):\n"
    "    try:\n"
    "        __import__(m)\n"
    "    except Exception:\n"
    "        missing.append(m)\n"
    "print('%d.%d.%d' % sys.version_info[:3])\n"
    "print(lib)\n"
    "print(' '.join(missing))\n";

/* Run `exe -E -c PROBE` without a shell; its output into buf. 0 when it exited 0. */
static int run_probe(const char *exe, char *buf, size_t n)
{
    int fds[2];
    if (pipe(fds) != 0) return -1;
    pid_t pid = fork();
    if (pid < 0) {
        close(fds[0]);
        close(fds[1]);
        return -1;
    }
    if (pid == 0) {
        int devnull = open("/dev/null", O_RDWR);
        dup2(fds[1], 1);
        if (devnull >= 0) {
            dup2(devnull, 0);
            dup2(devnull, 2);
        }
        close(fds[0]);
        char *argv[] = {(char *)exe, "-E", "-c", (char *)PROBE, NULL};
        execv(exe, argv);
        _exit(127);
    }
    close(fds[1]);
    size_t used = 0;
    struct timespec start;
    clock_gettime(CLOCK_MONOTONIC, &start);
    for (;;) {
        struct timespec now;
        clock_gettime(CLOCK_MONOTONIC, &now);
        long elapsed = (now.tv_sec - start.tv_sec) * 1000 + (now.tv_nsec - start.tv_nsec) / 1000000;
        if (elapsed > PROBE_TIMEOUT_MS) {
            kill(pid, SIGKILL);
            break;
        }
        struct pollfd pfd = {fds[0], POLLIN, 0};
        int r = poll(&pfd, 1, 200);
        if (r < 0 && errno != EINTR) break;
        if (r <= 0) continue;
        ssize_t got = read(fds[0], buf + used, n - 1 - used);
        if (got <= 0) break;
        used += (size_t)got;
        if (used + 1 >= n) break;
    }
    buf[used] = '\0';
    close(fds[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

/* Ask an executable what it is; fill c or say in report why it does not do. */
static int probe_executable(Candidate *c, char *report, size_t n)
{
    if (!is_file(c->exe) || access(c->exe, X_OK) != 0) {
        report_add(report, n, "%s: %s (not found)", c->origin, c->exe);
        return -1;
    }
    char out[3 * LOADER_PATH];
    if (run_probe(c->exe, out, sizeof out) != 0) {
        report_add(report, n, "%s: %s (does not run as Python 3)", c->origin, c->exe);
        return -1;
    }
    char *version = strtok(out, "\n");
    char *lib = strtok(NULL, "\n");
    char *missing = strtok(NULL, "\n");
    if (!version || !version_ok(version)) {
        report_add(report, n, "%s: %s (Python %s; 3.%d or newer is needed)", c->origin, c->exe,
                   version ? version : "?", MIN_MINOR);
        return -1;
    }
    if (!lib || !*lib || !is_file(lib)) {
        report_add(report, n, "%s: %s (Python %s has no shared libpython)", c->origin, c->exe, version);
        return -1;
    }
    if (missing && *missing) {
        report_add(report, n, "%s: %s (Python %s lacks %s)", c->origin, c->exe, version, missing);
        return -1;
    }
    snprintf(c->version, sizeof c->version, "%s", version);
    snprintf(c->lib, sizeof c->lib, "%s", lib);
    return 0;
}

/* ARESI_PYTHON naming a libpython: the executable beside it, if there is one, gives the prefix. */
static int from_library(Candidate *c, const char *lib, char *report, size_t n)
{
    if (!is_file(lib)) {
        report_add(report, n, "%s: %s (not found)", c->origin, lib);
        return -1;
    }
    int major = 0, minor = 0;
    const char *base = strrchr(lib, '/');
    base = base ? base + 1 : lib;
    if (sscanf(base, "libpython%d.%d", &major, &minor) != 2 || major != 3 || minor < MIN_MINOR) {
        report_add(report, n, "%s: %s (not a libpython 3.%d or newer)", c->origin, lib, MIN_MINOR);
        return -1;
    }
    snprintf(c->lib, sizeof c->lib, "%s", lib);
    snprintf(c->version, sizeof c->version, "%d.%d", major, minor);
    char prefix[LOADER_PATH];
    snprintf(prefix, sizeof prefix, "%s", lib);
    loader_dirname(prefix); /* .../lib or .../lib/<multiarch> */
    if (strstr(strrchr(prefix, '/') ? strrchr(prefix, '/') : prefix, "-linux-")) loader_dirname(prefix);
    loader_dirname(prefix);
    snprintf(c->exe, sizeof c->exe, "%s/bin/python%d.%d", prefix, major, minor);
    if (!is_file(c->exe)) c->exe[0] = '\0';
    return 0;
}

static int take_env(Candidate *c, char *report, size_t n)
{
    const char *value = getenv("ARESI_PYTHON");
    c->origin = "ARESI_PYTHON";
    if (!value || !*value) {
        report_add(report, n, "ARESI_PYTHON (not set)");
        return -1;
    }
    if (looks_like_library(value)) return from_library(c, value, report, n);
    snprintf(c->exe, sizeof c->exe, "%s", value);
    return probe_executable(c, report, n);
}

static int take_recorded(const LoaderConfig *cfg, Candidate *c, char *report, size_t n)
{
    c->origin = "the Python that built the FMU";
    if (!cfg->python_executable[0]) {
        report_add(report, n, "%s (none recorded)", c->origin);
        return -1;
    }
    if (!is_file(cfg->python_executable) || !is_file(cfg->python_library)) {
        report_add(report, n, "%s: %s (not found)", c->origin, cfg->python_executable);
        return -1;
    }
    snprintf(c->exe, sizeof c->exe, "%s", cfg->python_executable);
    snprintf(c->lib, sizeof c->lib, "%s", cfg->python_library);
    snprintf(c->version, sizeof c->version, "%s", cfg->python_version);
    return 0;
}

static int take_listed(Candidate *c, char *report, size_t n)
{
    static const char *fixed[] = {"/usr/local/bin/python3", "/usr/bin/python3"};
    const char *path = getenv("PATH");
    char tried[8][LOADER_PATH];
    int n_tried = 0;
    if (path && *path) {
        char copy[LOADER_PATH];
        snprintf(copy, sizeof copy, "%s", path);
        for (char *save = NULL, *dir = strtok_r(copy, ":", &save); dir && n_tried < 6;
             dir = strtok_r(NULL, ":", &save)) {
            char exe[LOADER_PATH];
            snprintf(exe, sizeof exe, "%s/python3", dir);
            if (is_file(exe)) snprintf(tried[n_tried++], LOADER_PATH, "%s", exe);
        }
    }
    int on_path = n_tried; /* tried[0 .. on_path - 1] came from PATH, the rest are the fixed places */
    for (size_t k = 0; k < sizeof fixed / sizeof *fixed; k++) snprintf(tried[n_tried++], LOADER_PATH, "%s", fixed[k]);
    for (int k = 0; k < n_tried; k++) {
        int seen = 0;
        for (int j = 0; j < k; j++) seen |= !strcmp(tried[j], tried[k]);
        if (seen) continue;
        c->origin = k < on_path ? "python3 on PATH" : "python3";
        snprintf(c->exe, sizeof c->exe, "%s", tried[k]);
        if (probe_executable(c, report, n) == 0) return 0;
    }
    return -1;
}

/* A Python string literal of s. */
static void py_literal(char *out, size_t n, const char *s)
{
    size_t k = 0;
    if (k + 1 < n) out[k++] = '\'';
    for (; *s && k + 5 < n; s++) {
        if (*s == '\\' || *s == '\'') out[k++] = '\\';
        out[k++] = *s;
    }
    if (k + 1 < n) out[k++] = '\'';
    out[k] = '\0';
}

static int same_interpreter(const LoaderConfig *cfg, const Candidate *c)
{
    return cfg->python_executable[0] && !strcmp(cfg->python_executable, c->exe);
}

static void *need(void *lib, const char *name, char *missing, size_t n)
{
    void *p = dlsym(lib, name);
    if (!p) report_add(missing, n, "%s", name);
    return p;
}

static int start(const LoaderConfig *cfg, const Candidate *c, char *report, size_t n)
{
    void *lib = dlopen(c->lib, RTLD_NOW | RTLD_GLOBAL);
    if (!lib) {
        report_add(report, n, "%s: cannot load %s (%s)", c->origin, c->lib, dlerror());
        return -1;
    }
    char missing[512] = "";
    int_void_fn is_initialized = (int_void_fn)need(lib, "Py_IsInitialized", missing, sizeof missing);
    init_ex_fn initialize = (init_ex_fn)need(lib, "Py_InitializeEx", missing, sizeof missing);
    set_wstr_fn set_program = (set_wstr_fn)need(lib, "Py_SetProgramName", missing, sizeof missing);
    set_wstr_fn set_home = (set_wstr_fn)need(lib, "Py_SetPythonHome", missing, sizeof missing);
    decode_fn decode = (decode_fn)need(lib, "Py_DecodeLocale", missing, sizeof missing);
    ptr_void_fn save_thread = (ptr_void_fn)need(lib, "PyEval_SaveThread", missing, sizeof missing);
    int *ignore_env = (int *)need(lib, "Py_IgnoreEnvironmentFlag", missing, sizeof missing);
    g_run = (run_fn)need(lib, "PyRun_SimpleString", missing, sizeof missing);
    g_gil_ensure = (gil_ensure_fn)need(lib, "PyGILState_Ensure", missing, sizeof missing);
    g_gil_release = (gil_release_fn)need(lib, "PyGILState_Release", missing, sizeof missing);
    if (missing[0]) {
        report_add(report, n, "%s: %s lacks %s", c->origin, c->lib, missing);
        return -1;
    }
    g_is_initialized = is_initialized;
    if (is_initialized()) return 0; /* the host had started this very libpython */

    if (c->exe[0]) {
        /* The program name makes Python find its prefix, and a venv's pyvenv.cfg, as that
         * executable would; the decoded string must outlive the interpreter. */
        set_program(decode(c->exe, NULL));
    } else {
        char home[LOADER_PATH];
        snprintf(home, sizeof home, "%s", c->lib);
        loader_dirname(home);
        loader_dirname(home);
        set_home(decode(home, NULL));
    }
    *ignore_env = 1;
    /* UTF-8 mode: file names are the bytes they are, whatever locale the host runs in (a C host with
     * no locale set has LC_CTYPE "C", where Python would otherwise encode paths as ASCII and refuse
     * an FMU unpacked under a folder named in any other script). */
    int *utf8_mode = (int *)dlsym(lib, "Py_UTF8Mode");
    if (utf8_mode) *utf8_mode = 1;
    initialize(0);
    g_owned = 1;
    if (same_interpreter(cfg, c) && cfg->n_sites > 0) {
        char code[LOADER_MAX_SITES * (LOADER_PATH + 8) + 128];
        size_t k = (size_t)snprintf(code, sizeof code, "import site\nfor p in [");
        for (int i = 0; i < cfg->n_sites && k < sizeof code; i++) {
            char lit[LOADER_PATH + 8];
            py_literal(lit, sizeof lit, cfg->sites[i]);
            k += (size_t)snprintf(code + k, sizeof code - k, "%s,", lit);
        }
        if (k < sizeof code) snprintf(code + k, sizeof code - k, "]:\n    site.addsitedir(p)\n");
        g_run(code);
    }
    save_thread(); /* release the GIL: pythonfmu takes it with PyGILState_Ensure on each call */
    return 0;
}

static int host_python(char *report, size_t n)
{
    int_void_fn is_initialized = (int_void_fn)dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (!is_initialized || !is_initialized()) return 1;
    str_void_fn version = (str_void_fn)dlsym(RTLD_DEFAULT, "Py_GetVersion");
    if (!version || !version_ok(version())) {
        report_add(report, n, "the host runs Python %s; 3.%d or newer is needed",
                   version ? version() : "?", MIN_MINOR);
        return -1;
    }
    return 0;
}

int python_ensure(const LoaderConfig *cfg, char *report, size_t n)
{
    int host = host_python(report, n);
    if (host <= 0) return host;
    Candidate c;
    memset(&c, 0, sizeof c);
    int found = take_env(&c, report, n) == 0;
    if (!found && !getenv("ARESI_PYTHON")) {
        memset(&c, 0, sizeof c);
        found = take_recorded(cfg, &c, report, n) == 0;
        if (!found) {
            memset(&c, 0, sizeof c);
            found = take_listed(&c, report, n) == 0;
        }
    }
    if (!found) {
        report_add(report, n,
                   "set ARESI_PYTHON to a Python 3.%d or newer executable that has numpy and scipy "
                   "(python3 -m pip install numpy scipy)", MIN_MINOR);
        return -1;
    }
    if (start(cfg, &c, report, n) != 0) return -1;
    report[0] = '\0';
    return 0;
}

void python_flush(void)
{
    if (!g_owned || !g_is_initialized || !g_is_initialized()) return;
    int gil = g_gil_ensure();
    g_run("import sys\nfor s in (sys.stdout, sys.stderr):\n    try:\n        s.flush()\n"
          "    except Exception:\n        pass\n");
    g_gil_release(gil);
}
