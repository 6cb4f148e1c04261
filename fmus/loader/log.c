/* The loader's messages to the host: the names of the FMI states, and the filter pythonfmu applies
 * (errors and warnings always; other messages while debug logging is on for their category, among
 * the categories of the instance's configuration). The one unit every other unit logs through. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "guard.h"

const char *loader_state_name(int s)
{
    switch (s) {
    case S_INSTANTIATED: return "instantiated";
    case S_INIT_MODE: return "initialization mode";
    case S_STEP_COMPLETE: return "step complete";
    case S_STEP_IN_PROGRESS: return "step in progress";
    case S_STEP_FAILED: return "step failed";
    case S_STEP_CANCELED: return "step canceled";
    case S_TERMINATED: return "terminated";
    case S_ERROR: return "error";
    case S_FATAL: return "fatal";
    default: return "?";
    }
}

static const char *status_category(fmi2Status status)
{
    switch (status) {
    case fmi2Warning: return "logStatusWarning";
    case fmi2Discard: return "logStatusDiscard";
    case fmi2Error: return "logStatusError";
    case fmi2Fatal: return "logStatusFatal";
    case fmi2Pending: return "logStatusPending";
    default: return "logAll";
    }
}

int loader_category_index(const LoaderConfig *cfg, const char *category)
{
    for (int k = 0; cfg && k < cfg->n_categories; k++)
        if (category && !strcmp(cfg->categories[k], category)) return k;
    return -1;
}

/* The host's logger takes a printf format: a message goes to it with each % doubled. */
static void deliver(const Instance *m, fmi2Status status, const char *category, const char *message)
{
    if (!m->host_logger) return;
    size_t n = strlen(message), extra = 0;
    for (size_t k = 0; k < n; k++) extra += message[k] == '%';
    char stack[1024];
    char *escaped = n + extra + 1 <= sizeof stack ? stack : malloc(n + extra + 1);
    if (!escaped) return;
    size_t j = 0;
    for (size_t k = 0; k < n; k++) {
        escaped[j++] = message[k];
        if (message[k] == '%') escaped[j++] = '%';
    }
    escaped[j] = '\0';
    m->host_logger(m->host_env, m->name ? m->name : "", status, category, escaped);
    if (escaped != stack) free(escaped);
}

void loader_emit(const Instance *m, fmi2Status status, const char *category, const char *message)
{
    if (status != fmi2OK && status != fmi2Pending) {
        deliver(m, status, status_category(status), message);
        return;
    }
    if (!m->logging_on) return;
    int k = loader_category_index(m->cfg, category);
    int all = loader_category_index(m->cfg, "logAll");
    int on = m->categories == ~0ULL || (k >= 0 && (m->categories >> k & 1)) ||
             (all >= 0 && (m->categories >> all & 1)) || !m->cfg || m->cfg->n_categories == 0;
    if (on) deliver(m, status, category && *category ? category : "logAll", message);
}

void log_error(const Instance *m, const char *fmt, ...)
{
    char message[LOADER_REPORT + 256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    deliver(m, fmi2Error, "logStatusError", message);
}

