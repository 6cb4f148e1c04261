/* The CPython functions of the fast path, found with dlsym in the process's global scope: there are
 * the symbols of a host that runs Python and those of the libpython the loader opened RTLD_GLOBAL. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>

#include "cpython_api.h"

CPythonApi py;

static pthread_mutex_t g_api_lock = PTHREAD_MUTEX_INITIALIZER;
static int g_api_state; /* 0 not tried, 1 loaded, -1 a function is missing */
static char g_api_missing[64];

#define FIND(field, symbol)                                                                          \
    do {                                                                                             \
        *(void **)&py.field = dlsym(RTLD_DEFAULT, symbol);                                           \
        if (!py.field && !g_api_missing[0]) snprintf(g_api_missing, sizeof g_api_missing, "%s", symbol); \
    } while (0)

int cpython_api_load(char *missing, size_t n)
{
    pthread_mutex_lock(&g_api_lock);
    if (!g_api_state) {
        FIND(GILState_Ensure, "PyGILState_Ensure");
        FIND(GILState_Release, "PyGILState_Release");
        FIND(IncRef, "Py_IncRef");
        FIND(DecRef, "Py_DecRef");
        FIND(GetModule, "PyImport_GetModule");
        FIND(GetAttr, "PyObject_GetAttr");
        FIND(InternFromString, "PyUnicode_InternFromString");
        FIND(Vectorcall, "PyObject_Vectorcall");
        FIND(VectorcallMethod, "PyObject_VectorcallMethod");
        FIND(FloatFromDouble, "PyFloat_FromDouble");
        FIND(FloatAsDouble, "PyFloat_AsDouble");
        FIND(LongAsLong, "PyLong_AsLong");
        FIND(LongFromUnsignedLong, "PyLong_FromUnsignedLong");
        FIND(BytesFromStringAndSize, "PyBytes_FromStringAndSize");
        FIND(ListNew, "PyList_New");
        FIND(ListSetItem, "PyList_SetItem");
        FIND(ListGetItem, "PyList_GetItem");
        FIND(ListSize, "PyList_Size");
        FIND(ListSetSlice, "PyList_SetSlice");
        FIND(IsTrue, "PyObject_IsTrue");
        FIND(ErrOccurred, "PyErr_Occurred");
        FIND(ErrFetch, "PyErr_Fetch");
        FIND(ErrClear, "PyErr_Clear");
        FIND(Repr, "PyObject_Repr");
        FIND(Type, "PyObject_Type");
        FIND(AsUTF8AndSize, "PyUnicode_AsUTF8AndSize");
        FIND(None, "_Py_NoneStruct");
        g_api_state = g_api_missing[0] ? -1 : 1;
    }
    int ok = g_api_state > 0;
    if (!ok && missing) snprintf(missing, n, "%s", g_api_missing);
    pthread_mutex_unlock(&g_api_lock);
    return ok ? 0 : -1;
}
