/* What the fmi2 functions of the loader share: instance states, the table of allowed calls,
 * the instance and FMU-state records, pythonfmu's functions, and the checks every call makes. */
#ifndef ARESI_GUARD_H
#define ARESI_GUARD_H

#include <stdarg.h>

#include "fmi2Functions.h"
#include "loader.h"

enum {
    S_INSTANTIATED = 1 << 0,
    S_INIT_MODE = 1 << 1,
    S_STEP_COMPLETE = 1 << 2,
    S_STEP_IN_PROGRESS = 1 << 3,
    S_STEP_FAILED = 1 << 4,
    S_STEP_CANCELED = 1 << 5,
    S_TERMINATED = 1 << 6,
    S_ERROR = 1 << 7,
    S_FATAL = 1 << 8,
};

/* Where each call is allowed (the standard's table). fmi2FreeInstance is accepted in every state,
 * fatal included: the table leaves a fatal instance no way out, and a host must release it. */
#define M_ANY_LIVE (S_INSTANTIATED | S_INIT_MODE | S_STEP_COMPLETE | S_STEP_IN_PROGRESS | S_STEP_FAILED | \
                    S_STEP_CANCELED | S_TERMINATED | S_ERROR | S_FATAL)
#define M_RESET (S_INSTANTIATED | S_INIT_MODE | S_STEP_COMPLETE | S_STEP_FAILED | S_STEP_CANCELED | \
                 S_TERMINATED | S_ERROR)
#define M_DEBUG_LOGGING (M_RESET | S_STEP_IN_PROGRESS)
#define M_FMU_STATE M_RESET
#define M_SETUP S_INSTANTIATED
#define M_ENTER_INIT S_INSTANTIATED
#define M_EXIT_INIT S_INIT_MODE
#define M_TERMINATE (S_STEP_COMPLETE | S_STEP_FAILED)
#define M_GET (S_INIT_MODE | S_STEP_COMPLETE | S_STEP_FAILED | S_STEP_CANCELED | S_TERMINATED | S_ERROR)
#define M_SET_REAL (S_INSTANTIATED | S_INIT_MODE | S_STEP_COMPLETE)
#define M_SET_OTHER (S_INSTANTIATED | S_INIT_MODE | S_STEP_COMPLETE)
#define M_DIRECTIONAL M_GET
#define M_INPUT_DERIVATIVES (S_INSTANTIATED | S_INIT_MODE | S_STEP_COMPLETE)
#define M_OUTPUT_DERIVATIVES (S_STEP_COMPLETE | S_STEP_FAILED | S_STEP_CANCELED | S_TERMINATED | S_ERROR)
#define M_DO_STEP S_STEP_COMPLETE
#define M_CANCEL_STEP S_STEP_IN_PROGRESS
#define M_STATUS (S_STEP_COMPLETE | S_STEP_IN_PROGRESS | S_STEP_FAILED | S_TERMINATED)

/* pythonfmu's library, opened once. */
typedef struct {
    void *handle;
    void (*finalize)(void);
    fmi2InstantiateTYPE *Instantiate;
    fmi2FreeInstanceTYPE *FreeInstance;
    fmi2SetupExperimentTYPE *SetupExperiment;
    fmi2EnterInitializationModeTYPE *EnterInitializationMode;
    fmi2ExitInitializationModeTYPE *ExitInitializationMode;
    fmi2TerminateTYPE *Terminate;
    fmi2ResetTYPE *Reset;
    fmi2GetRealTYPE *GetReal;
    fmi2GetIntegerTYPE *GetInteger;
    fmi2GetBooleanTYPE *GetBoolean;
    fmi2GetStringTYPE *GetString;
    fmi2SetRealTYPE *SetReal;
    fmi2SetIntegerTYPE *SetInteger;
    fmi2SetBooleanTYPE *SetBoolean;
    fmi2SetStringTYPE *SetString;
    fmi2GetFMUstateTYPE *GetFMUstate;
    fmi2SetFMUstateTYPE *SetFMUstate;
    fmi2FreeFMUstateTYPE *FreeFMUstate;
    fmi2SerializedFMUstateSizeTYPE *SerializedFMUstateSize;
    fmi2SerializeFMUstateTYPE *SerializeFMUstate;
    fmi2DeSerializeFMUstateTYPE *DeSerializeFMUstate;
    fmi2GetDirectionalDerivativeTYPE *GetDirectionalDerivative;
    fmi2SetRealInputDerivativesTYPE *SetRealInputDerivatives;
    fmi2GetRealOutputDerivativesTYPE *GetRealOutputDerivatives;
    fmi2DoStepTYPE *DoStep;
    fmi2CancelStepTYPE *CancelStep;
    fmi2GetStatusTYPE *GetStatus;
    fmi2GetRealStatusTYPE *GetRealStatus;
    fmi2GetIntegerStatusTYPE *GetIntegerStatus;
    fmi2GetBooleanStatusTYPE *GetBooleanStatus;
    fmi2GetStringStatusTYPE *GetStringStatus;
} Inner;

typedef struct Box Box;
typedef struct Instance Instance;
typedef struct ModelRef ModelRef;

struct Box { /* an FMU state handed to the host */
    fmi2FMUstate handle;    /* what the host holds: a number never handed out twice (fmu_state.c) */
    Instance *owner;
    fmi2FMUstate inner;     /* pythonfmu's state */
    int machine;            /* the instance's state when it was taken */
    size_t inner_size;      /* pythonfmu's serialized size, 0 until asked */
    Box *next;
};

struct Instance {
    const LoaderConfig *cfg;               /* the FMU's record (config.c), the same for every instance */
    fmi2Component inner;
    int state;
    int logging_on;
    unsigned long long categories; /* bit k: cfg category k on */
    char *name;
    fmi2CallbackLogger host_logger;
    fmi2ComponentEnvironment host_env;
    int layered;                           /* made by another API's layer: host_env is its record */
    fmi2CallbackFunctions inner_callbacks; /* what pythonfmu's library holds on to */
    Box *boxes;
    ModelRef *model;                       /* the loader's references to pythonfmu's model object (fast_path.c) */
    int fast;                              /* the calls a master makes each step take the fast path */
    int inner_fatal;                       /* pythonfmu answered fmi2Fatal (a Python exception reached it) */
    int want_fast;                         /* the path chosen at fmi2Instantiate, kept through fmi2Reset */
    char fast_why[256];                    /* and why */
    Instance *next;
};

extern Inner g_inner;

/* fmi3_layer.c: the record of the live instance c, or NULL; no message */
const LoaderConfig *loader_config_of(fmi2Component c);
/* The live instance c, if `function` is allowed in its state; otherwise NULL, with a message. */
Instance *checked(fmi2Component c, const char *function, int allowed);
/* The call the host made, while another API's layer (fmi3_layer.c) serves it through the fmi2
 * functions: a pointer that is no instance is said on stderr under this name (there is no logger). */
extern __thread const char *loader_host_call;
/* The layer's record of c (its host_env), for a layer that has just had a call on c succeed (so c is
 * live); NULL when c was made through the fmi2 functions themselves. */
fmi2ComponentEnvironment loader_host_env(fmi2Component c);
/* A call's outcome moves the instance on: to `next` (if not 0) when it succeeded. */
fmi2Status after(Instance *m, fmi2Status status, int next);
/* log.c: a message to the host's logger, filtered as pythonfmu's are (errors and warnings always,
 * others while debug logging is on for their category). */
void loader_emit(const Instance *m, fmi2Status status, const char *category, const char *message);
void log_error(const Instance *m, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
const char *loader_state_name(int state);
/* The position of a log category among cfg's, or -1. */
int loader_category_index(const LoaderConfig *cfg, const char *category);
/* values.c: 1 (with a message) when a value reference, or a value set, breaks the model description. */
int loader_values_refused(Instance *m, const char *function, char type, int set,
                          const fmi2ValueReference vr[], size_t nvr, const void *values);

/* fast_path.c: 1 for the fast path, 0 for pythonfmu (why says which and why), -1 for a value of
 * ARESI_LOADER_FAST_PATH that is no choice (why is the message). */
int fast_path_choice(const LoaderConfig *cfg, char *why, size_t n);
/* After pythonfmu made the model's object (fmi2Instantiate, fmi2Reset): take it from the stub's
 * registry and hold it (on both paths); its calls take the fast path if `wanted`. */
void fast_path_adopt(Instance *m, int wanted, const char *function, const char *why);
void fast_path_release(Instance *m);
fmi2Status fast_path_get_real(Instance *m, const fmi2ValueReference vr[], size_t n, fmi2Real value[]);
fmi2Status fast_path_get_integer(Instance *m, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]);
fmi2Status fast_path_set_real(Instance *m, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]);
fmi2Status fast_path_do_step(Instance *m, fmi2Real t, fmi2Real h);
/* 1 when the fast path answered the inquiry (its own steps' record), 0 to ask pythonfmu. */
int fast_path_real_status(Instance *m, fmi2StatusKind kind, fmi2Real *value);
int fast_path_boolean_status(Instance *m, fmi2StatusKind kind, fmi2Boolean *value);

/* pythonfmu.c: what the loader assumes of pythonfmu 0.7's library, each numbered there. */
/* 1: a string pythonfmu can be handed (not NULL, strict UTF-8) */
int pythonfmu_takes_string(const char *text);
/* 2: the URI pythonfmu is handed for the resources folder; -1 (why says why) for a folder it would misread */
int pythonfmu_resources_uri(const char *folder, char *uri, size_t n, char *why, size_t wn);
/* 3: the text of a message the inner library logged (formatted into buf only for a C runtime that
 * passes printf formats, cfg->inner_formats) */
const char *pythonfmu_message(const LoaderConfig *cfg, char *buf, size_t n, const char *text, va_list ap);
/* 4: before the library goes */
void pythonfmu_before_unload(const Inner *inner);
/* 5: 1 once pythonfmu has released its references to m's model object (after a Python exception) */
int pythonfmu_released_references(const Instance *m);

#endif
