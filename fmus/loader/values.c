/* Values a host sets or gets, checked against the model description before pythonfmu sees them.
 *
 * The build records every variable in resources/aresi_loader.cfg ("var=VR TYPE CAUSALITY
 * VARIABILITY MIN MAX NAME"). pythonfmu accepts a set on an output, a fixed parameter mid-run or a
 * value outside the declared range, and answers an unknown value reference or a wrong type with
 * fmi2Fatal; FMI 2.0 (sections 2.1.7 and 4.2.4) makes each of these an error of the caller. Here they
 * get fmi2Error and one message naming the call, the variable and the rule, as the Python master's
 * gate (orchestrator/cosim/values.py) gives for the same mistakes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "guard.h"

static const char *type_name(char t)
{
    return t == 'R' ? "Real" : t == 'I' ? "Integer" : t == 'B' ? "Boolean" : "String";
}

static const LoaderVar *find(const LoaderConfig *cfg, char type, fmi2ValueReference vr)
{
    /* value references are 0..n-1 in the build's order: try the direct slot first */
    if (vr < (fmi2ValueReference)cfg->n_vars && cfg->vars[vr].vr == vr && cfg->vars[vr].type == type)
        return &cfg->vars[vr];
    for (int k = 0; k < cfg->n_vars; k++)
        if (cfg->vars[k].vr == vr && cfg->vars[k].type == type) return &cfg->vars[k];
    return NULL;
}

/* Why this state forbids setting v, or NULL (FMI 2.0, section 4.2.4: before and in initialization,
 * inputs and non-constant parameters; once stepping, inputs and tunable parameters only). */
static const char *set_rule(const LoaderVar *v, int state)
{
    switch (v->causality) {
    case 'i': return NULL;
    case 'p':
        if (v->variability == 'k') return "it is a constant";
        if (state & (S_INSTANTIATED | S_INIT_MODE)) return NULL;
        return v->variability == 't' ? NULL : "it is a fixed parameter, which only changes before initialization ends";
    case 'o': return "it is an output (the FMU computes it)";
    case 'c': return "it is a calculated parameter (the FMU computes it)";
    case 'l': return "it is a local variable (the FMU computes it)";
    default: return "it is not a parameter or an input";
    }
}

static void show(char *buf, size_t n, char type, const void *values, size_t k)
{
    if (type == 'R') snprintf(buf, n, "%.17g", ((const fmi2Real *)values)[k]);
    else if (type == 'I') snprintf(buf, n, "%d", ((const fmi2Integer *)values)[k]);
    else if (type == 'B') snprintf(buf, n, "%d", ((const fmi2Boolean *)values)[k]);
    else snprintf(buf, n, "a string");
}

int loader_values_refused(Instance *m, const char *function, char type, int set,
                          const fmi2ValueReference vr[], size_t nvr, const void *values)
{
    if (m->cfg->n_vars == 0) return 0; /* an FMU built before variables were recorded */
    for (size_t k = 0; k < nvr; k++) {
        const LoaderVar *v = find(m->cfg, type, vr[k]);
        if (!v) {
            log_error(m, "%s: no %s variable has the value reference %u", function, type_name(type), vr[k]);
            return 1;
        }
        if (!set) continue;
        const char *rule = set_rule(v, m->state);
        if (rule) {
            log_error(m, "%s: %s.%s cannot be set in the state '%s': %s", function, m->name, v->name,
                      loader_state_name(m->state), rule);
            return 1;
        }
        if (type == 'S') {
            const char *text = ((const fmi2String *)values)[k];
            if (!pythonfmu_takes_string(text)) {
                log_error(m, "%s: %s.%s: %s", function, m->name, v->name,
                          text ? "the value is not UTF-8; FMI 2.0 strings are UTF-8" : "the value is a NULL pointer");
                return 1;
            }
            continue;
        }
        double x = type == 'R' ? ((const fmi2Real *)values)[k] : type == 'I' ? ((const fmi2Integer *)values)[k] : 0.0;
        int finite = type != 'R' || isfinite(x);
        int below = (type == 'R' || type == 'I') && v->has_min && x < v->min;
        int above = (type == 'R' || type == 'I') && v->has_max && x > v->max;
        if (finite && !below && !above) continue;
        char shown[64]; /* formatted only for a refusal: snprintf of every value set was most of a call's cost */
        show(shown, sizeof shown, type, values, k);
        if (!finite) {
            log_error(m, "%s: %s.%s = %s: not a finite number", function, m->name, v->name, shown);
            return 1;
        }
        if (below) {
            log_error(m, "%s: %s.%s = %s: below its declared minimum %g", function, m->name, v->name, shown, v->min);
            return 1;
        }
        if (above) {
            log_error(m, "%s: %s.%s = %s: above its declared maximum %g", function, m->name, v->name, shown, v->max);
            return 1;
        }
    }
    return 0;
}
