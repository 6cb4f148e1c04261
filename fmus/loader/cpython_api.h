/* The CPython functions the loader's fast path calls, looked up at run time in the interpreter the
 * process runs (the host's own, or the one the loader started), so that one loader binary serves
 * CPython 3.11, 3.12 and 3.13. Only functions of the C API that all three export are used, never a
 * macro that reads an object's layout (which changed in 3.12): reference counts through Py_IncRef and
 * Py_DecRef, lists through PyList_Size and PyList_GetItem. Python.h is not included. */
#ifndef ARESI_CPYTHON_API_H
#define ARESI_CPYTHON_API_H

#include <stddef.h>
#include <sys/types.h>

typedef struct _object PyObject; /* opaque: never dereferenced here */
typedef ssize_t Py_ssize_t;

typedef struct {
    int (*GILState_Ensure)(void);
    void (*GILState_Release)(int);
    void (*IncRef)(PyObject *);
    void (*DecRef)(PyObject *);
    PyObject *(*GetModule)(PyObject *);
    PyObject *(*GetAttr)(PyObject *, PyObject *);
    PyObject *(*InternFromString)(const char *);
    PyObject *(*Vectorcall)(PyObject *, PyObject *const *, size_t, PyObject *);
    PyObject *(*VectorcallMethod)(PyObject *, PyObject *const *, size_t, PyObject *);
    PyObject *(*FloatFromDouble)(double);
    double (*FloatAsDouble)(PyObject *);
    long (*LongAsLong)(PyObject *);
    PyObject *(*LongFromUnsignedLong)(unsigned long);
    PyObject *(*BytesFromStringAndSize)(const char *, Py_ssize_t);
    PyObject *(*ListNew)(Py_ssize_t);
    int (*ListSetItem)(PyObject *, Py_ssize_t, PyObject *);
    PyObject *(*ListGetItem)(PyObject *, Py_ssize_t);
    Py_ssize_t (*ListSize)(PyObject *);
    int (*ListSetSlice)(PyObject *, Py_ssize_t, Py_ssize_t, PyObject *);
    int (*IsTrue)(PyObject *);
    PyObject *(*ErrOccurred)(void);
    void (*ErrFetch)(PyObject **, PyObject **, PyObject **);
    void (*ErrClear)(void);
    PyObject *(*Repr)(PyObject *);
    PyObject *(*Type)(PyObject *);
    const char *(*AsUTF8AndSize)(PyObject *, Py_ssize_t *);
    PyObject *None; /* the Py_None object (_Py_NoneStruct) */
} CPythonApi;

extern CPythonApi py;

/* 0 when every function was found (the table is filled once per process); otherwise -1, and
 * `missing` names the first absent one. Call with an interpreter running in the process. */
int cpython_api_load(char *missing, size_t n);

#endif
