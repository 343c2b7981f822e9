"""The generated equations as a C extension module, built with the machine's C compiler.

The body is the same straight-line program as the Python module's (:func:`stridyn.symbolic.emit.body`),
printed as C twice: one ``static`` kernel for one state, and one for four consecutive states whose every
temporary is a four-lane vector (gcc's vector extension, compiled for AVX2 and used by the batch only on
a CPU that has it; the same operations in the same order, so the same numbers). In both, what only B
needs comes last, under ``if (B)``: B (most of the arithmetic) is computed only when asked for, and every
entry of every output is written (structural zeros too), so no output needs zeroing. Four entry points:
a batch into seven arrays, one state into a flat buffer, into seven arrays, into fresh arrays. Why C and
not numba: numba's compile time grows with the statement count far faster than gcc's (measured in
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


class _VecPrinter(_CPrinter):
    """:class:`_CPrinter` for the four-lane kernel: ``sin``/``cos`` lane by lane (the only functions the
    recursion writes, of the joint angles); with any other function there is no four-lane kernel."""

    def _print_sin(self, expr):
        return f"vsin({self.doprint(expr.args[0])})"

    def _print_cos(self, expr):
        return f"vcos({self.doprint(expr.args[0])})"


def _lane_functions_only(exprs) -> bool:
    """Only sin and cos (which the four-lane kernel has) among the functions of ``exprs``."""
    return all({type(f).__name__ for f in sp.sympify(e).atoms(sp.Function)} <= {"sin", "cos"} for e in exprs)


# order of the outputs in the flat buffer (one_flat) and the kernels' arguments: B last, so a buffer
# without B is a prefix of one with it
_ORDER = ("H", "coriolis", "gravity", "A", "d", "G", "B")


def _split(der):
    """(definitions every output but B needs, their writes, definitions only B needs, B's writes); every
    entry of every output is written (structural zeros as 0.0), so outputs need no zeroing."""
    n, npairs = der.n, len(der.products)
    width = {"H": n, "B": npairs, "A": 3, "G": 3}
    given = {(arr, idx): e for arr, idx, e in emit._outputs(der)}
    shapes = {"H": (n, n), "coriolis": (n,), "gravity": (n,), "A": (n, 3), "d": (n,), "G": (n, 3), "B": (n, npairs)}
    writes = {"core": [], "B": []}
    for arr in _ORDER:
        for idx in np.ndindex(*shapes[arr]):
            key = (idx[1], idx[0]) if arr == "H" and idx[0] > idx[1] else idx  # H: the upper triangle mirrored
            flat = idx[0] * width[arr] + idx[1] if len(idx) == 2 else idx[0]
            writes["B" if arr == "B" else "core"].append((arr, flat, given.get((arr, key), sp.Integer(0))))
    core = der.tape.used([e for _, _, e in writes["core"]])
    seen = {s for s, _ in core}
    only_b = [d for d in der.tape.used([e for _, _, e in writes["B"]]) if d[0] not in seen]
    return core, writes["core"], only_b, writes["B"]


def _lines(defs, writes, pr, lanes: set | None) -> list[str]:
    """C lines of definitions and output writes; ``lanes``: the names holding four states (the four-lane
    kernel; a definition of the gravity and parameters alone stays one double), None for one state."""
    out = []
    for s, e in defs:
        vec = lanes is not None and any(a.name in lanes for a in e.free_symbols)
        if vec:
            lanes.add(s.name)
        out.append(f"const {'vd' if vec else 'double'} {s.name} = {pr.doprint(e)};")
    for arr, flat, e in writes:
        value = pr.doprint(e)
        if lanes is None:
            out.append(f"{arr}[{flat}] = {value};")
        else:
            vec = any(a.name in lanes for a in sp.sympify(e).free_symbols)
            out.append(f"{'PUT' if vec else 'PUT1'}({arr}, {flat}, {value});")
    return out


def _inputs(der, lanes: set | None) -> list[str]:
    """C lines naming the inputs; one state, or four (``lanes`` then receives the names of four lanes)."""
    lines = [f"const double {s.name} = gp[{k}];" for k, s in enumerate(der.gravity_world)]
    lines += [f"const double {s.name} = gp[{k + 3}];" for k, s in enumerate(der.parameters)]
    for arr, stride, syms in (("q", "N_J", der.q), ("qd", "N_J", der.qd),
                              ("base", "bs", [*der.rotation, *der.omega, *der.alpha, *der.accel])):
        for k, s in enumerate(syms):
            if lanes is None:
                lines.append(f"const double {s.name} = {arr}[{k}];")
            else:
                lanes.add(s.name)
                lines.append(f"const vd {s.name} = LANES({arr}, {stride}, {k});")
    return lines


def c_source(der, module_name: str) -> str:
    """The C extension module ``module_name`` (an identifier made by the cache) of derivation ``der``.

    Raises:
        GenerationError: as :func:`stridyn.symbolic.emit.body`.
    """
    if not module_name.isidentifier() or not module_name.isascii():
        raise GenerationError(f"C module name {module_name!r} is not an ASCII identifier", module_name)
    n, npairs = der.n, len(der.products)
    emit.body(der)  # the finiteness check of the numbers
    core, core_w, only_b, b_w = _split(der)
    pr = _CPrinter()
    body = _inputs(der, None) + _lines(core, core_w, pr, None)
    body_b = _lines(only_b, b_w, pr, None)
    vbody, vbody_b, vector = [], [], int(_lane_functions_only([e for _, e in core + only_b]))
    if vector:
        vpr, lanes = _VecPrinter(), set()
        vbody = _inputs(der, lanes) + _lines(core, core_w, vpr, lanes)
        vbody_b = _lines(only_b, b_w, vpr, lanes)
    sizes = dict(zip(("H", "coriolis", "gravity", "A", "d", "B", "G"), (n * n, n, n, 3 * n, n, n * npairs, 3 * n)))
    ordered = [sizes[k] for k in _ORDER]
    offsets = [int(x) for x in np.cumsum([0] + ordered[:-1])]
    sep = "\n    "
    return _TEMPLATE.format(name=module_name, body=sep.join(body), body_b=sep.join(body_b), vbody=sep.join(vbody),
                            vbody_b=sep.join(vbody_b), vector=vector, n=n, npairs=npairs,
                            ngp=3 + len(der.parameters), total=sum(ordered), total_nob=sum(ordered) - sizes["B"],
                            sizes=", ".join(map(str, ordered)), offsets=", ".join(map(str, offsets)))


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
#define TOTAL_NO_B {total_nob}
#if defined(__x86_64__) && defined(__GNUC__)
#define VECTOR {vector}
#else
#define VECTOR 0
#endif
/* sizes and flat-buffer offsets in the order H, coriolis, gravity, A, d, G, B (B last: optional) */
static const Py_ssize_t SIZES[7] = {{{sizes}}};
static const Py_ssize_t OFFSETS[7] = {{{offsets}}};
/* argument k of the entry points (Dynamics order H, coriolis, gravity, A, d, B, G) -> index in SIZES */
static const int SLOT[7] = {{0, 1, 2, 3, 4, 6, 5}};

/* the kernels' outputs, in kernel order */
#define OUTPUTS double *restrict H, double *restrict coriolis, double *restrict gravity, double *restrict A, \
    double *restrict d, double *restrict G, double *restrict B

/* one state; B may be NULL (then nothing B alone needs is computed). Every entry is written. */
static void kernel(const double *restrict q, const double *restrict qd, const double *restrict base,
                   const double *restrict gp, OUTPUTS)
{{
    {body}
    if (B) {{
    {body_b}
    }}
}}

#if VECTOR
/* four consecutive states at once, each temporary a vector of four lanes (gcc's vector extension), compiled for
   AVX2 only and called only where the CPU has it (__builtin_cpu_supports; else the batch runs kernel() state by
   state), so the cached extension runs on any x86-64; the same operations in the same order as kernel(), lane
   by lane (no FMA: AVX2 alone does not enable it), hence the same numbers */
typedef double vd __attribute__((vector_size(32)));
#define LANEWISE(f) __attribute__((target("avx2"))) static inline vd v##f(vd x) \
    {{ vd r = {{f(x[0]), f(x[1]), f(x[2]), f(x[3])}}; return r; }}
LANEWISE(sin)
LANEWISE(cos)
#define LANES(a, s, k) ((vd){{(a)[k], (a)[(s) + (k)], (a)[2 * (s) + (k)], (a)[3 * (s) + (k)]}})
#define S_H (N_J * N_J)
#define S_coriolis N_J
#define S_gravity N_J
#define S_A (3 * N_J)
#define S_d N_J
#define S_G (3 * N_J)
#define S_B (N_J * N_P)
#define PUT(arr, k, v) do {{ const vd t_ = (v); arr[k] = t_[0]; arr[S_##arr + (k)] = t_[1]; \
    arr[2 * S_##arr + (k)] = t_[2]; arr[3 * S_##arr + (k)] = t_[3]; }} while (0)
#define PUT1(arr, k, v) do {{ const double t_ = (v); arr[k] = t_; arr[S_##arr + (k)] = t_; \
    arr[2 * S_##arr + (k)] = t_; arr[3 * S_##arr + (k)] = t_; }} while (0)

__attribute__((target("avx2")))
static void kernel4(const double *restrict q, const double *restrict qd, const double *restrict base, Py_ssize_t bs,
                    const double *restrict gp, OUTPUTS)
{{
    {vbody}
    if (B) {{
    {vbody_b}
    }}
}}
#endif

static int all_finite(const double *x, Py_ssize_t m)
{{
    for (Py_ssize_t k = 0; k < m; k++)
        if (!isfinite(x[k])) return 0;
    return 1;
}}

/* an aligned, native, C-contiguous float64 ndarray (exactly: no subclass, e.g. no masked array) of `ndim`
   dimensions (numpy's macros: no copy, no buffer) */
typedef struct {{ double *buf; Py_ssize_t len; npy_intp *shape; }} arr_t;

static int take(PyObject *o, arr_t *v, int writable, int ndim)
{{
    PyArrayObject *a = (PyArrayObject *)o;
    if (!PyArray_CheckExact(o) || PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_ISNOTSWAPPED(a) || !PyArray_ISALIGNED(a)
            || !PyArray_IS_C_CONTIGUOUS(a) || (writable && !PyArray_ISWRITEABLE(a)) || PyArray_NDIM(a) != ndim) {{
        PyErr_SetString(PyExc_ValueError, "arrays must be C-contiguous float64 of the right dimensions");
        return -1;
    }}
    v->buf = (double *)PyArray_DATA(a);
    v->len = PyArray_SIZE(a);
    v->shape = PyArray_DIMS(a);
    return 0;
}}

/* the outputs args[0..6] (Dynamics order; B, args[5], may be None) into o[] in kernel order; N = 0: one state */
static int outputs(PyObject *const *args, Py_ssize_t N, double **o)
{{
    static const int dims[7] = {{2, 1, 1, 2, 1, 2, 2}};
    for (int k = 0; k < 7; k++) {{
        arr_t v;
        int slot = SLOT[k];
        if (k == 5 && args[k] == Py_None) {{ o[slot] = NULL; continue; }}
        if (take(args[k], &v, 1, dims[k] + (N > 0)) < 0) return -1;
        if ((N > 0 && v.shape[0] != N) || v.len != (N > 0 ? N : 1) * SIZES[slot]) {{
            PyErr_SetString(PyExc_ValueError, "output shapes");
            return -1;
        }}
        o[slot] = v.buf;
    }}
    return 0;
}}

/* rows(q (N, n), qd (N, n), base (M, 18), gp, H, coriolis, gravity, A, d, B or None, G): the batch */
static PyObject *rows(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{{
    static const int dims[4] = {{2, 2, 2, 1}};
    arr_t v[4];
    double *o[7];
    if (nargs != 11) {{ PyErr_SetString(PyExc_TypeError, "rows takes 11 arguments"); return NULL; }}
    for (int k = 0; k < 4; k++)
        if (take(args[k], &v[k], 0, dims[k]) < 0) return NULL;
    Py_ssize_t N = v[0].shape[0];
    int ok = v[0].shape[1] == N_J && v[1].shape[0] == N && v[1].shape[1] == N_J && v[2].shape[1] == 18
             && (v[2].shape[0] == 1 || v[2].shape[0] == N) && v[3].len == N_GP;
    if (!ok) {{ PyErr_SetString(PyExc_ValueError, "input shapes"); return NULL; }}
    if (N == 0) Py_RETURN_NONE;  /* an empty batch: nothing to write (outputs() reads N = 0 as one state) */
    if (outputs(args + 4, N, o) < 0) return NULL;
    const double *q = v[0].buf, *qd = v[1].buf, *base = v[2].buf, *gp = v[3].buf;
    if (!all_finite(q, N * N_J) || !all_finite(qd, N * N_J) || !all_finite(base, v[2].len) || !all_finite(gp, N_GP)) {{
        PyErr_SetString(PyExc_ValueError, "non-finite input"); return NULL;
    }}
    Py_ssize_t bs = v[2].shape[0] > 1 ? 18 : 0, i = 0;
#define AT(k) (o[k] ? o[k] + i * SIZES[k] : NULL)
    Py_BEGIN_ALLOW_THREADS
#if VECTOR
    if (__builtin_cpu_supports("avx2"))
        for (; i + 4 <= N; i += 4)
            kernel4(q + i * N_J, qd + i * N_J, base + i * bs, bs, gp, AT(0), AT(1), AT(2), AT(3), AT(4), AT(5), AT(6));
#endif
    for (; i < N; i++)
        kernel(q + i * N_J, qd + i * N_J, base + i * bs, gp, AT(0), AT(1), AT(2), AT(3), AT(4), AT(5), AT(6));
    Py_END_ALLOW_THREADS
#undef AT
    Py_RETURN_NONE;
}}

static int one_inputs(PyObject *const *args, arr_t *v)
{{
    static const int dims[4] = {{1, 1, 2, 1}};
    for (int k = 0; k < 4; k++)
        if (take(args[k], &v[k], 0, dims[k]) < 0) return -1;
    if (v[0].len != N_J || v[1].len != N_J || v[2].len != 18 || v[3].len != N_GP) {{
        PyErr_SetString(PyExc_ValueError, "input shapes"); return -1;
    }}
    if (!all_finite(v[0].buf, N_J) || !all_finite(v[1].buf, N_J) || !all_finite(v[2].buf, 18) || !all_finite(v[3].buf, N_GP)) {{
        PyErr_SetString(PyExc_ValueError, "non-finite input"); return -1;
    }}
    return 0;
}}

/* one_flat(q (n,), qd (n,), base (1, 18), gp, buf (TOTAL,) or (TOTAL_NO_B,)): one state into the flat buffer
   (H, coriolis, gravity, A, d, G, then B when the buffer holds it) */
static PyObject *one_flat(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{{
    arr_t v[5];
    if (nargs != 5) {{ PyErr_SetString(PyExc_TypeError, "one_flat takes 5 arrays"); return NULL; }}
    if (one_inputs(args, v) < 0) return NULL;
    if (take(args[4], &v[4], 1, 1) < 0) return NULL;
    if (v[4].len != TOTAL && v[4].len != TOTAL_NO_B) {{
        PyErr_SetString(PyExc_ValueError, "output shapes"); return NULL;
    }}
    double *b = v[4].buf;
    kernel(v[0].buf, v[1].buf, v[2].buf, v[3].buf, b + OFFSETS[0], b + OFFSETS[1], b + OFFSETS[2], b + OFFSETS[3],
           b + OFFSETS[4], b + OFFSETS[5], v[4].len == TOTAL ? b + OFFSETS[6] : NULL);
    Py_RETURN_NONE;
}}

/* one_into(q, qd, base, gp, H, coriolis, gravity, A, d, B or None, G): one state into seven arrays */
static PyObject *one_into(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{{
    arr_t v[4];
    double *o[7];
    if (nargs != 11) {{ PyErr_SetString(PyExc_TypeError, "one_into takes 11 arguments"); return NULL; }}
    if (one_inputs(args, v) < 0 || outputs(args + 4, 0, o) < 0) return NULL;
    kernel(v[0].buf, v[1].buf, v[2].buf, v[3].buf, o[0], o[1], o[2], o[3], o[4], o[5], o[6]);
    Py_RETURN_NONE;
}}

/* one_new(q, qd, base, gp, cls, with_B): one state into fresh arrays (views of one new, uninitialised
   buffer: the kernel writes every entry), returned as an instance of cls (a tuple type of seven: Dynamics),
   B None unless with_B is true */
static PyArray_Descr *f8;

static PyObject *one_new(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{{
    static npy_intp shapes[7][2] = {{{{N_J, N_J}}, {{N_J, 0}}, {{N_J, 0}}, {{N_J, 3}}, {{N_J, 0}}, {{N_J, N_P}}, {{N_J, 3}}}};
    static const int nd[7] = {{2, 1, 1, 2, 1, 2, 2}};
    arr_t v[4];
    double *o[7];
    if (nargs != 6) {{ PyErr_SetString(PyExc_TypeError, "one_new takes 6 arguments"); return NULL; }}
    PyTypeObject *cls = (PyTypeObject *)args[4];
    if (!PyType_Check(args[4]) || !PyType_IsSubtype(cls, &PyTuple_Type)
            || cls->tp_basicsize != PyTuple_Type.tp_basicsize) {{
        PyErr_SetString(PyExc_TypeError, "one_new: cls must be a tuple type without fields of its own"); return NULL;
    }}
    int with_b = PyObject_IsTrue(args[5]);
    if (with_b < 0 || one_inputs(args, v) < 0) return NULL;
    npy_intp total = with_b ? TOTAL : TOTAL_NO_B;
    PyObject *buf = PyArray_EMPTY(1, &total, NPY_DOUBLE, 0);
    if (buf == NULL) return NULL;
    double *b = (double *)PyArray_DATA((PyArrayObject *)buf);
    PyObject *out = cls->tp_alloc(cls, 7);
    for (int k = 0; out && k < 7; k++) {{
        int slot = SLOT[k];
        PyObject *a;
        if (k == 5 && !with_b) {{ Py_INCREF(Py_None); a = Py_None; o[slot] = NULL; }}
        else {{
            o[slot] = b + OFFSETS[slot];
            Py_INCREF(f8);
            a = PyArray_NewFromDescr(&PyArray_Type, f8, nd[k], shapes[k], NULL, o[slot], NPY_ARRAY_CARRAY, NULL);
            if (a == NULL) {{ Py_CLEAR(out); break; }}
            Py_INCREF(buf);
            if (PyArray_SetBaseObject((PyArrayObject *)a, buf) < 0) {{ Py_DECREF(a); Py_CLEAR(out); break; }}
        }}
        PyTuple_SET_ITEM(out, k, a);
    }}
    Py_DECREF(buf);
    if (out) kernel(v[0].buf, v[1].buf, v[2].buf, v[3].buf, o[0], o[1], o[2], o[3], o[4], o[5], o[6]);
    return out;
}}

static PyMethodDef methods[] = {{
    {{"rows", (PyCFunction)(void (*)(void))rows, METH_FASTCALL, "The batch into seven arrays (B may be None)."}},
    {{"one_flat", (PyCFunction)(void (*)(void))one_flat, METH_FASTCALL, "One state into a flat buffer."}},
    {{"one_into", (PyCFunction)(void (*)(void))one_into, METH_FASTCALL, "One state into seven arrays (B may be None)."}},
    {{"one_new", (PyCFunction)(void (*)(void))one_new, METH_FASTCALL, "One state into fresh arrays."}},
    {{NULL, NULL, 0, NULL}}
}};

static struct PyModuleDef moduledef = {{PyModuleDef_HEAD_INIT, "{name}", NULL, -1, methods}};

PyMODINIT_FUNC PyInit_{name}(void)
{{
    import_array();
    f8 = PyArray_DescrFromType(NPY_DOUBLE);
    return f8 ? PyModule_Create(&moduledef) : NULL;
}}
"""
