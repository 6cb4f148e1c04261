/* What the loader assumes of pythonfmu 0.7's library (libpythonfmu-export.so), in one place.
 *
 * Each assumption was read from pythonfmu 0.7.0's C++ export (pythonfmu/pythonfmu-export/src) and is
 * shown by a test; the Python half (the stub pythonfmu imports, the export library the build takes,
 * the version check) is fmus/pythonfmu_export.py, and docs/fmu_loader.md, "What we assume of
 * pythonfmu", lists both. Another pythonfmu version is refused by the build, so these hold for every
 * FMU the build makes:
 *
 *  1. Strings: it makes a Python str of every string it is handed (instance name, GUID, resource
 *     location, String values) with PyUnicode_FromString, and dereferences the NULL it returns for
 *     bytes that are not UTF-8. pythonfmu_takes_string.
 *  2. The resource location: it takes the text after "file://" as the folder and decodes nothing
 *     in it but "%20". pythonfmu_resources_uri.
 *  3. Messages: its logger callback's format argument is finished text (the model's and the host's
 *     strings, a '%' among them) with no arguments. pythonfmu_message.
 *  4. Unloading: it releases its interpreter state twice when its library goes (a static's
 *     destructor, then onLibraryUnload). pythonfmu_before_unload.
 *  5. An exception: when a Python exception reaches it, it answers fmi2Fatal and releases its
 *     references to the model's object, log queue and class (cleanPyObject), then releases them once
 *     more when the instance is freed. pythonfmu_released_references.
 *  6. It is instantiated with logging on and filters nothing itself: the loader's filter (log.c) is
 *     the one the host sees. fmi2Reset makes a new model object (fast_path_adopt takes it again).
 *
 * The contract with the model's object (the methods the fast path and the refusals call, and the
 * record the build writes) is versioned apart: LOADER_CONTRACT in loader.h.
 */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "guard.h"

int pythonfmu_takes_string(const char *text)
{
    return text && loader_valid_utf8(text);
}

int pythonfmu_resources_uri(const char *folder, char *uri, size_t n, char *why, size_t wn)
{
    if (!pythonfmu_takes_string(folder)) {
        snprintf(why, wn, "the resource folder's path is not UTF-8");
        return -1;
    }
    if (strstr(folder, "%20")) {
        snprintf(why, wn, "the resource folder's path holds the characters %%20, which the FMU's runtime "
                          "(pythonfmu) reads as a space: move the FMU to another folder");
        return -1;
    }
    if ((size_t)snprintf(uri, n, "file://%s", folder) >= n) {
        snprintf(why, wn, "the resource location is longer than %zu bytes", n - 8);
        return -1;
    }
    return 0;
}

const char *pythonfmu_message(const LoaderConfig *cfg, char *buf, size_t n, const char *text, va_list ap)
{
    if (!cfg->inner_formats) return text; /* never a format: pythonfmu's text is finished */
    vsnprintf(buf, n, text, ap);          /* a C runtime of the build's (the system FMU's container) */
    return buf;
}

void pythonfmu_before_unload(const Inner *inner)
{
    /* Resetting the interpreter state while the library is whole makes both later releases no-ops.
     * The caller's handler is registered after the library was opened, so it runs before the
     * library's own exit handlers, at exit and when the host unloads this FMU. */
    if (inner->finalize) inner->finalize();
}

int pythonfmu_released_references(const Instance *m)
{
    return m->inner_fatal;
}
