/* The build's record (resources/aresi_loader.cfg), the FMU's own paths, and the failure report. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "loader.h"

void report_add(char *report, size_t n, const char *fmt, ...)
{
    size_t used = strlen(report);
    if (used + 3 >= n) return;
    if (used > 0) {
        strcpy(report + used, "; ");
        used += 2;
    }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(report + used, n - used, fmt, ap);
    va_end(ap);
}

/* One recorded variable ("var=VR TYPE CAUSALITY VARIABILITY MIN MAX NAME") into the record. */
static int add_variable(LoaderConfig *cfg, const char *line)
{
    LoaderVar v;
    char min[64], max[64];
    memset(&v, 0, sizeof v);
    if (sscanf(line, "%u %c %c %c %63s %63s %255s", &v.vr, &v.type, &v.causality, &v.variability, min, max,
               v.name) != 7)
        return -1;
    v.has_min = strcmp(min, "-") != 0;
    v.has_max = strcmp(max, "-") != 0;
    v.min = v.has_min ? strtod(min, NULL) : 0.0;
    v.max = v.has_max ? strtod(max, NULL) : 0.0;
    LoaderVar *grown = realloc(cfg->vars, (cfg->n_vars + 1) * sizeof *grown);
    if (!grown) return -1;
    cfg->vars = grown;
    cfg->vars[cfg->n_vars++] = v;
    return 0;
}

static void copy_value(char *dst, size_t n, const char *src)
{
    snprintf(dst, n, "%s", src);
}

int loader_read_config(const char *path, LoaderConfig *cfg, char *err, size_t n)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->needs_python = 1;
    FILE *f = fopen(path, "r");
    if (!f) {
        report_add(err, n, "cannot read %s (the FMU is incomplete: rebuild it)", path);
        return -1;
    }
    char line[LOADER_PATH + 64];
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = '\0';
        if (line[0] == '#' || line[0] == '\0') continue;
        char *eq = strchr(line, '=');
        if (!eq) continue;
        *eq = '\0';
        const char *key = line, *value = eq + 1;
        if (!strcmp(key, "guid")) copy_value(cfg->guid, sizeof cfg->guid, value);
        else if (!strcmp(key, "inner")) copy_value(cfg->inner, sizeof cfg->inner, value);
        else if (!strcmp(key, "contract")) cfg->contract = atoi(value);
        else if (!strcmp(key, "python_executable"))
            copy_value(cfg->python_executable, sizeof cfg->python_executable, value);
        else if (!strcmp(key, "python_library"))
            copy_value(cfg->python_library, sizeof cfg->python_library, value);
        else if (!strcmp(key, "python_version"))
            copy_value(cfg->python_version, sizeof cfg->python_version, value);
        else if (!strcmp(key, "site") && cfg->n_sites < LOADER_MAX_SITES)
            copy_value(cfg->sites[cfg->n_sites++], LOADER_PATH, value);
        else if (!strcmp(key, "category") && cfg->n_categories < LOADER_MAX_CATEGORIES)
            copy_value(cfg->categories[cfg->n_categories++], 64, value);
        else if (!strcmp(key, "python")) cfg->needs_python = strcmp(value, "none") != 0;
        else if (!strcmp(key, "slave_module")) copy_value(cfg->slave_module, sizeof cfg->slave_module, value);
        else if (!strcmp(key, "fast_path")) cfg->fast_path = !strcmp(value, "1");
        else if (!strcmp(key, "inner_formats")) cfg->inner_formats = !strcmp(value, "1");
        else if (!strcmp(key, "note") && cfg->n_notes < 8)
            copy_value(cfg->notes[cfg->n_notes++], sizeof cfg->notes[0], value);
        else if (!strcmp(key, "var") && add_variable(cfg, value) != 0) {
            report_add(err, n, "%s: malformed variable line 'var=%s' (rebuild the FMU)", path, value);
            fclose(f);
            return -1;
        }
    }
    fclose(f);
    if (cfg->contract != LOADER_CONTRACT) {
        report_add(err, n, "%s was written for loader contract %d, and this FMU's loader reads contract %d (the "
                           "FMU holds parts of two builds: rebuild it)", path, cfg->contract, LOADER_CONTRACT);
        return -1;
    }
    if (!cfg->guid[0]) {
        report_add(err, n, "%s records no GUID (the FMU is incomplete: rebuild it)", path);
        return -1;
    }
    if (!cfg->inner[0]) {
        report_add(err, n, "%s names no runtime library (the FMU is incomplete: rebuild it)", path);
        return -1;
    }
    return 0;
}

static int hex(int c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* Strict UTF-8, as CPython decodes it: no overlong form, no surrogate, nothing above U+10FFFF (FMI 2.0
 * strings are UTF-8; what pythonfmu is handed must be, pythonfmu.c 1). */
int loader_valid_utf8(const char *text)
{
    const unsigned char *s = (const unsigned char *)text;
    while (*s) {
        unsigned c = *s++;
        if (c < 0x80) continue;
        int extra = c >= 0xC2 && c <= 0xDF ? 1 : c >= 0xE0 && c <= 0xEF ? 2 : c >= 0xF0 && c <= 0xF4 ? 3 : -1;
        if (extra < 0) return 0;
        /* the second byte's range where the lead byte narrows it (Unicode 15, table 3-7) */
        unsigned lo = c == 0xE0 ? 0xA0 : c == 0xF0 ? 0x90 : 0x80;
        unsigned hi = c == 0xED ? 0x9F : c == 0xF4 ? 0x8F : 0xBF;
        if (*s < lo || *s > hi) return 0;
        s++;
        for (int k = 1; k < extra; k++, s++)
            if ((*s & 0xC0) != 0x80) return 0;
    }
    return 1;
}

/* The text with every byte that is not printable ASCII as \xNN, for a message about it. */
void loader_escape_bytes(const char *text, char *out, size_t n)
{
    size_t j = 0;
    for (const unsigned char *s = (const unsigned char *)text; *s && j + 5 < n; s++) {
        if (*s >= 0x20 && *s < 0x7F && *s != '\\') out[j++] = (char)*s;
        else j += (size_t)snprintf(out + j, n - j, "\\x%02x", *s);
    }
    if (n) out[j < n ? j : n - 1] = '\0';
}

/* The folder a resource location names, as bytes (FMI 2.0, section 2.1.6: an absolute file URI).
 * Taken: file:///a/b, file:/a/b, file://localhost/a/b (scheme and host in any case), percent-escapes
 * of any byte but NUL, raw UTF-8. A raw '?' or '#', and a '%' that begins no escape, are part of the
 * path: a resources folder has no query or fragment, and hosts that build the URI by pasting a path
 * mean the character. Refused, with the reason in `why`: NULL, empty, another scheme or host, a
 * relative path (what pythonfmu cannot take of a path is pythonfmu_resources_uri's). */
int loader_uri_to_path(const char *uri, char *path, size_t n, char *why, size_t wn)
{
    if (!uri) {
        snprintf(why, wn, "the resource location is NULL");
        return -1;
    }
    if (strncasecmp(uri, "file:", 5) != 0) {
        snprintf(why, wn, "the resource location is not a file URI (it must begin with file:)");
        return -1;
    }
    const char *p = uri + 5;
    if (p[0] == '/' && p[1] == '/') {
        const char *host = p + 2, *slash = strchr(host, '/');
        size_t len = slash ? (size_t)(slash - host) : strlen(host);
        if (!slash || !(len == 0 || (len == 9 && !strncasecmp(host, "localhost", 9)))) {
            snprintf(why, wn, "the resource location names a host other than this machine (only file:///path, "
                              "file:/path and file://localhost/path are local)");
            return -1;
        }
        p = slash;
    }
    if (*p != '/') {
        snprintf(why, wn, "the resource location is not an absolute path");
        return -1;
    }
    size_t k = 0;
    for (; *p; p++) {
        if (k + 1 >= n) {
            snprintf(why, wn, "the resource location is longer than %zu bytes", n - 1);
            return -1;
        }
        if (*p == '%' && hex(p[1]) >= 0 && hex(p[2]) >= 0) {
            char c = (char)(hex(p[1]) * 16 + hex(p[2]));
            if (!c) {
                snprintf(why, wn, "the resource location holds an escaped NUL byte");
                return -1;
            }
            path[k++] = c;
            p += 2;
        } else {
            path[k++] = *p;
        }
    }
    path[k] = '\0';
    while (k > 1 && path[k - 1] == '/') path[--k] = '\0';
    return 0;
}

int loader_own_path(char *path, size_t n)
{
    Dl_info info;
    if (!dladdr((void *)&loader_own_path, &info) || !info.dli_fname) return -1;
    char resolved[PATH_MAX];
    if (!realpath(info.dli_fname, resolved)) return -1;
    snprintf(path, n, "%s", resolved);
    return 0;
}

void loader_dirname(char *path)
{
    char *slash = strrchr(path, '/');
    if (slash && slash != path) *slash = '\0';
    else if (slash) slash[1] = '\0';
}
