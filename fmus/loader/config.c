/* The build's record (resources/aresi_loader.cfg), the FMU's own paths, and the failure report. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

static void copy_value(char *dst, size_t n, const char *src)
{
    snprintf(dst, n, "%s", src);
}

int loader_read_config(const char *path, LoaderConfig *cfg, char *err, size_t n)
{
    memset(cfg, 0, sizeof *cfg);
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
        else if (!strcmp(key, "var") && loader_add_variable(cfg, value) != 0) {
            report_add(err, n, "%s: malformed variable line 'var=%s' (rebuild the FMU)", path, value);
            fclose(f);
            return -1;
        }
    }
    fclose(f);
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

/* file:///a/b, file:/a/b and file://localhost/a/b, percent-decoded; a plain path is taken as it is. */
int loader_uri_to_path(const char *uri, char *path, size_t n)
{
    if (!uri || !*uri) return -1;
    const char *p = uri;
    if (!strncmp(p, "file://localhost/", 17)) p += 16;
    else if (!strncmp(p, "file:///", 8)) p += 7;
    else if (!strncmp(p, "file:/", 6)) p += 5;
    else if (strstr(p, "://")) return -1;
    size_t k = 0;
    for (; *p && k + 1 < n; p++) {
        if (*p == '%' && hex(p[1]) >= 0 && hex(p[2]) >= 0) {
            path[k++] = (char)(hex(p[1]) * 16 + hex(p[2]));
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
