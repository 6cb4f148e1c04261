/* The FMU loader: the binary an Ares-I FMU presents to its host, in front of pythonfmu's library.
 *
 * It finds and starts a CPython when the host runs none, loads pythonfmu's library (renamed inside
 * binaries/<platform>/) and forwards each fmi2 call to it, after checking the call against the FMI
 * 2.0 co-simulation state machine. Errors and warnings always reach the host's logger. See
 * docs/fmu_loader.md for the design and the search order for Python.
 */
#ifndef ARESI_LOADER_H
#define ARESI_LOADER_H

#include <stddef.h>

#define LOADER_PATH 4096
#define LOADER_MAX_SITES 16
#define LOADER_MAX_CATEGORIES 32
#define LOADER_REPORT 4096

/* The contract between the FMU build and the model's object on one side and this loader on the
 * other: the record's lines (config.c), the stub's _aresi_take (fmus/pythonfmu_export.py) and the
 * methods of the model's object the loader calls (fmus/base.py: real_reader, integer_reader,
 * real_writer, do_step, _get_log_queue, instance_name, _aresi_exit_init, _aresi_state_refusal), with
 * their arguments and results. A change to any of them is a new number on both sides: the build
 * writes its number into the record ("contract="), the model's object carries it (_aresi_contract),
 * and this loader refuses a record, and keeps off the fast path a model, of another number.
 * fmus/loader/__init__.py and fmus/base.py hold the Python side's LOADER_CONTRACT. */
#define LOADER_CONTRACT 1

/* One variable of the model description, as the build recorded it ("var=" lines). */
typedef struct {
    unsigned int vr;
    char type;         /* R Real, I Integer, B Boolean, S String */
    char causality;    /* p parameter, c calculatedParameter, i input, o output, l local, x independent */
    char variability;  /* k constant, f fixed, t tunable, d discrete, c continuous */
    int has_min, has_max;
    double min, max;
    char name[256];
} LoaderVar;

/* What the build recorded in resources/aresi_loader.cfg (key=value lines). */
typedef struct {
    char guid[128];
    char inner[256];                       /* pythonfmu's library, a file name in binaries/<platform> */
    char python_executable[LOADER_PATH];   /* the interpreter that built the FMU */
    char python_library[LOADER_PATH];      /* its libpython */
    char python_version[32];               /* "3.11.7" */
    int n_sites;
    char sites[LOADER_MAX_SITES][LOADER_PATH];  /* its site-packages folders */
    int n_categories;
    char categories[LOADER_MAX_CATEGORIES][64]; /* the model description's LogCategories */
    int n_vars;
    LoaderVar *vars;                       /* the model description's variables */
    int needs_python;                      /* 0 ("python=none"): the inner runtime is plain C (a container) */
    int inner_formats;                     /* 1: the inner runtime's messages are printf formats with arguments */
    char slave_module[256];                /* the stub module pythonfmu imports ("slave_module=") */
    int fast_path;                         /* 1: the fast path is the default ("fast_path=1") */
    int n_notes;
    char notes[8][128];                    /* inner messages that are start-up traces, not errors ("note=") */
    int contract;                          /* the LOADER_CONTRACT the build wrote it for ("contract=") */
} LoaderConfig;

/* config.c */
int loader_read_config(const char *path, LoaderConfig *cfg, char *err, size_t n);
int loader_uri_to_path(const char *uri, char *path, size_t n, char *why, size_t wn);
int loader_own_path(char *path, size_t n);
void loader_dirname(char *path);
int loader_valid_utf8(const char *text);
void loader_escape_bytes(const char *text, char *out, size_t n);

/* python_runtime.c: 0 when a Python >= 3.11 runs in the process (started here if need be); otherwise
 * -1 and `report` says what was tried and what to set. */
int python_ensure(const LoaderConfig *cfg, char *report, size_t n);
/* Flush the interpreter's standard streams if this loader started it (called at exit). */
void python_flush(void);

/* config.c: append one problem to a report (what went wrong, and what to do), "; "-separated */
void report_add(char *report, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

#endif
