"""The generated equations as a C extension module, built with the machine's C compiler.

The body is the same straight-line program as the Python module's (:func:`stridyn.symbolic.emit.body`),
printed as C: one ``static`` kernel for one state, called by four entry points (a batch into seven
arrays, one state into a flat buffer, into seven arrays, into fresh arrays). Why C and not numba:
numba's compile time grows with the statement count far faster than gcc's (measured in
``docs/symbolic.md``: seconds per hundred temporaries against milliseconds), and a CPython entry point
parses its arguments in less time than numba's dispatcher. The source contains no name from the
description (only numbers and the generator's own identifiers), so nothing in it is data.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sysconfig
from pathlib import Path

import numpy as np
import sympy as sp
from sympy.printing.c import C99CodePrinter

from stridyn.errors import GenerationError
from stridyn.symbolic import emit


class _CPrinter(C99CodePrinter):
    """C99 with floats at full precision, numbers folded to doubles and small powers as products."""

    def _print_Float(self, expr):
        return repr(float(expr))

    def _print_Rational(self, expr):
        return repr(float(expr))

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Pow(self, expr):
        if expr.is_number:
            return repr(float(expr))
        b, e = expr.base, expr.exp
        if e == 2:
            x = self.parenthesize(b, 100)
            return f"({x}*{x})"
        if e == -1:
            return f"(1.0/{self.parenthesize(b, 100)})"
        return super()._print_Pow(expr)

    def _print_Mul(self, expr):
        c, rest = expr.as_coeff_Mul()
        if c.is_number and not c.is_Integer and rest.is_number:
            return repr(float(expr))
        return super()._print_Mul(expr)


def compiler() -> str | None:
    """The C compiler: ``$CC``, else ``cc`` or ``gcc`` on the PATH; None when there is none."""
    for name in (os.environ.get("CC"), "cc", "gcc"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def c_source(der, module_name: str) -> str:
    """The C extension module ``module_name`` (an identifier made by the cache) of derivation ``der``.

    Raises:
        GenerationError: as :func:`stridyn.symbolic.emit.body`.
    """
    if not module_name.isidentifier() or not module_name.isascii():
        raise GenerationError(f"C module name {module_name!r} is not an ASCII identifier", module_name)
    n, npairs = der.n, len(der.products)
    outs = emit._outputs(der)
    defs = der.tape.used([o[2] for o in outs])
    emit.body(der)  # the finiteness check of the numbers
    pr = _CPrinter()
    params = list(der.parameters)
    ngp = 3 + len(params)
    lines = [f"const double {s.name} = gp[{k}];" for k, s in enumerate(der.gravity_world)]
    lines += [f"const double {s.name} = gp[{k + 3}];" for k, s in enumerate(params)]
    lines += [f"const double {s.name} = q[{k}];" for k, s in enumerate(der.q)]
    lines += [f"const double {s.name} = qd[{k}];" for k, s in enumerate(der.qd)]
    lines += [f"const double {s.name} = base[{k}];"
              for k, s in enumerate([*der.rotation, *der.omega, *der.alpha, *der.accel])]
    lines += [f"const double {s.name} = {pr.doprint(e)};" for s, e in defs]
    width = {"H": n, "B": npairs, "A": 3, "G": 3}
    for arr, idx, e in outs:
        flat = idx[0] * width[arr] + idx[1] if len(idx) == 2 else idx[0]
        lines.append(f"{arr}[{flat}] = {pr.doprint(e)};")
        if arr == "H" and idx[0] != idx[1]:
            lines.append(f"H[{idx[1] * n + idx[0]}] = H[{flat}];")
    body = "\n    ".join(lines)
    sizes = (n * n, n, n, 3 * n, n, n * npairs, 3 * n)
    offsets = [int(x) for x in np.cumsum((0,) + sizes[:-1])]
    total = sum(sizes)
    return _TEMPLATE.format(name=module_name, body=body, n=n, npairs=npairs, ngp=ngp, total=total,
                            sizes=", ".join(map(str, sizes)), offsets=", ".join(map(str, offsets)))


def build(source: str, c_path: Path, so_path: Path) -> None:
    """Compile ``source`` (written to ``c_path``) into the extension ``so_path``.

    Raises:
        GenerationError: no compiler, or the compiler failed (its message included).
    """
    cc = compiler()
    if cc is None:
        raise GenerationError("no C compiler (cc, gcc or $CC) for backend='c'; use backend='numba' or 'numpy'", None)
    c_path.write_text(source)
    include = [sysconfig.get_paths()["include"], np.get_include()]
    cmd = [cc, "-O2", "-fno-math-errno", "-fPIC", "-shared", "-w", *(f"-I{p}" for p in include),
           str(c_path), "-o", str(so_path), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
    if proc.returncode != 0:
        raise GenerationError(f"the C compiler failed on {c_path.name}: {proc.stderr.strip()[-2000:]}", c_path.name)


_TEMPLATE = r"""/* Generated by stridyn.symbolic: the equations of motion of one chain (see the Python module). */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <math.h>

#define N_J {n}
#define N_P {npairs}
#define N_GP {ngp}
#define TOTAL {total}
static const Py_ssize_t SIZES[7] = {{{sizes}}};
static const Py_ssize_t OFFSETS[7] = {{{offsets}}};

static void kernel(const double *restrict q, const double *restrict qd, const double *restrict base,
                   const double *restrict gp, double *restrict H, double *restrict coriolis,
                   double *restrict gravity, double *restrict A, double *restrict d, double *restrict B,
                   double *restrict G)
{{
    {body}
}}

static int all_finite(const double *x, Py_ssize_t m)
{{
    for (Py_ssize_t k = 0; k < m; k++)
        if (!isfinite(x[k])) return 0;
    return 1;
}}

/* an aligned, native, C-contiguous float64 ndarray of `ndim` dimensions (numpy's macros: no copy, no buffer) */
typedef struct {{ double *buf; Py_ssize_t len; npy_intp *shape; }} arr_t;

static int take(PyObject *o, arr_t *v, int writable, int ndim)
{{
    PyArrayObject *a = (PyArrayObject *)o;
    if (!PyArray_Check(o) || PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_ISNOTSWAPPED(a) || !PyArray_ISALIGNED(a)
            || !PyArray_IS_C_CONTIGUOUS(a) || (writable && !PyArray_ISWRITEABLE(a)) || PyArray_NDIM(a) != ndim) {{
        PyErr_SetString(PyExc_ValueError, "arrays must be C-contiguous float64 of the right dimensions");
        return -1;
    }}
    v->buf = (double *)PyArray_DATA(a);
    v->len = PyArray_SIZE(a);
    v->shape = PyArray_DIMS(a);
    return 0;
}}

#define release(v, m) ((void)0)

/* rows(q (N, n), qd (N, n), base (M, 18), gp, H, coriolis, gravity, A, d, B, G): the batch */
static PyObject *rows(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{{
    static const int dims[11] = {{2, 2, 2, 1, 3, 2, 2, 3, 2, 3, 3}};
    arr_t v[11];
    if (nargs != 11) {{ PyErr_SetString(PyExc_TypeError, "rows takes 11 arrays"); return NULL; }}
    for (int k = 0; k < 11; k++)
        if (take(args[k], &v[k], k >= 4, dims[k]) < 0) {{ release(v, k); return NULL; }}
    Py_ssize_t N = v[0].shape[0];
    int ok = v[0].shape[1] == N_J && v[1].shape[0] == N && v[1].shape[1] == N_J && v[2].shape[1] == 18
             && (v[2].shape[0] == 1 || v[2].shape[0] == N) && v[3].len == N_GP;
    for (int k = 0; k < 7 && ok; k++) ok = v[4 + k].shape[0] == N && v[4 + k].len == N * SIZES[k];
    if (!ok) {{ release(v, 11); PyErr_SetString(PyExc_ValueError, "input or output shapes"); return NULL; }}
    const double *q = v[0].buf, *qd = v[1].buf, *base = v[2].buf, *gp = v[3].buf;
    if (!all_finite(q, N * N_J) || !all_finite(qd, N * N_J) || !all_finite(base, v[2].len) || !all_finite(gp, N_GP)) {{
        release(v, 11); PyErr_SetString(PyExc_ValueError, "non-finite input"); return NULL;
    }}
    Py_ssize_t bs = v[2].shape[0] > 1 ? 18 : 0;
    double *o[7];
    for (int k = 0; k < 7; k++) o[k] = v[4 + k].buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < N; i++)
        kernel(q + i * N_J, qd + i * N_J, base + i * bs, gp, o[0] + i * SIZES[0], o[1] + i * SIZES[1],
               o[2] + i * SIZES[2], o[3] + i * SIZES[3], o[4] + i * SIZES[4], o[5] + i * SIZES[5], o[6] + i * SIZES[6]);
    Py_END_ALLOW_THREADS
    release(v, 11);
    Py_RETURN_NONE;
}}

static int one_inputs(PyObject *const *args, arr_t *v)
{{
    static const int dims[4] = {{1, 1, 2, 1}};
    for (int k = 0; k < 4; k++)
        if (take(args[k], &v[k], 0, dims[k]) < 0) {{ release(v, k); return -1; }}
    if (v[0].len != N_J || v[1].len != N_J || v[2].len != 18 || v[3].len != N_GP) {{
        release(v, 4); PyErr_SetString(PyExc_ValueError, "input shapes"); return -1;
    }}
    if (!all_finite(v[0].buf, N_J) || !all_finite(v[1].buf, N_J) || !all_finite(v[2].buf, 18) || !all_finite(v[3].buf, N_GP)) {{
        release(v, 4); PyErr_SetString(PyExc_ValueError, "non-finite input"); return -1;
    }}
    return 0;
}}

/* one_flat(q (n,), qd (n,), base (1, 18), gp, buf (TOTAL,)): one state into the flat buffer */
static PyObject *one_flat(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{{
    arr_t v[5];
    if (nargs != 5) {{ PyErr_SetString(PyExc_TypeError, "one_flat takes 5 arrays"); return NULL; }}
    if (one_inputs(args, v) < 0) return NULL;
    if (take(args[4], &v[4], 1, 1) < 0) {{ release(v, 4); return NULL; }}
    if (v[4].len != TOTAL) {{ release(v, 5); PyErr_SetString(PyExc_ValueError, "output shapes"); return NULL; }}
    double *b = v[4].buf;
    kernel(v[0].buf, v[1].buf, v[2].buf, v[3].buf, b + OFFSETS[0], b + OFFSETS[1], b + OFFSETS[2], b + OFFSETS[3],
           b + OFFSETS[4], b + OFFSETS[5], b + OFFSETS[6]);
    release(v, 5);
    Py_RETURN_NONE;
}}

/* one_into(q, qd, base, gp, H, coriolis, gravity, A, d, B, G): one state into seven arrays */
static PyObject *one_into(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{{
    static const int dims[7] = {{2, 1, 1, 2, 1, 2, 2}};
    arr_t v[11];
    if (nargs != 11) {{ PyErr_SetString(PyExc_TypeError, "one_into takes 11 arrays"); return NULL; }}
    if (one_inputs(args, v) < 0) return NULL;
    for (int k = 0; k < 7; k++)
        if (take(args[4 + k], &v[4 + k], 1, dims[k]) < 0) {{ release(v, 4 + k); return NULL; }}
    for (int k = 0; k < 7; k++)
        if (v[4 + k].len != SIZES[k]) {{ release(v, 11); PyErr_SetString(PyExc_ValueError, "output shapes"); return NULL; }}
    kernel(v[0].buf, v[1].buf, v[2].buf, v[3].buf, v[4].buf, v[5].buf, v[6].buf, v[7].buf, v[8].buf, v[9].buf,
           v[10].buf);
    release(v, 11);
    Py_RETURN_NONE;
}}

/* one_new(q, qd, base, gp): one state into fresh arrays, returned as a tuple of seven */
static PyObject *one_new(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{{
    static npy_intp shapes[7][2] = {{{{N_J, N_J}}, {{N_J, 0}}, {{N_J, 0}}, {{N_J, 3}}, {{N_J, 0}}, {{N_J, N_P}}, {{N_J, 3}}}};
    static const int nd[7] = {{2, 1, 1, 2, 1, 2, 2}};
    arr_t v[4];
    if (nargs != 4) {{ PyErr_SetString(PyExc_TypeError, "one_new takes 4 arrays"); return NULL; }}
    if (one_inputs(args, v) < 0) return NULL;
    PyObject *out = PyTuple_New(7);
    double *p[7];
    for (int k = 0; out && k < 7; k++) {{
        PyObject *a = PyArray_ZEROS(nd[k], shapes[k], NPY_DOUBLE, 0);
        if (a == NULL) {{ Py_CLEAR(out); break; }}
        p[k] = (double *)PyArray_DATA((PyArrayObject *)a);
        PyTuple_SET_ITEM(out, k, a);
    }}
    if (out) kernel(v[0].buf, v[1].buf, v[2].buf, v[3].buf, p[0], p[1], p[2], p[3], p[4], p[5], p[6]);
    release(v, 4);
    return out;
}}

static PyMethodDef methods[] = {{
    {{"rows", (PyCFunction)(void (*)(void))rows, METH_FASTCALL, "The batch into seven arrays."}},
    {{"one_flat", (PyCFunction)(void (*)(void))one_flat, METH_FASTCALL, "One state into a flat buffer."}},
    {{"one_into", (PyCFunction)(void (*)(void))one_into, METH_FASTCALL, "One state into seven arrays."}},
    {{"one_new", (PyCFunction)(void (*)(void))one_new, METH_FASTCALL, "One state into fresh arrays."}},
    {{NULL, NULL, 0, NULL}}
}};

static struct PyModuleDef moduledef = {{PyModuleDef_HEAD_INIT, "{name}", NULL, -1, methods}};

PyMODINIT_FUNC PyInit_{name}(void)
{{
    import_array();
    return PyModule_Create(&moduledef);
}}
"""
