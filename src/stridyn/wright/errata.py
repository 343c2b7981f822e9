"""Errata of Wright's four-link-leg paper, computed by comparing every published entry with Pinocchio.

Each entry of H, B, G, A (eqs 21-24), the gravity-direction vector and the velocity-product basis of
eq 18, and each d_i (eqs 25-39) is evaluated as printed over random parameter sets, configurations and
body motions, and compared with :func:`~stridyn.wright.reference.reference_eom`; the corrected
expression is checked the same way. The inverse-kinematics lines (eq 43) come from
``stridyn.wright.ik_errata`` when it is installed.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from stridyn.errata import ErrataRecord, check_sampling
from stridyn.wright import equations as eqs
from stridyn.wright.model import base_state, wright_model
from stridyn.wright.params import BaseMotion, LegParameters
from stridyn.wright.reference import P, reference_eom

TITLE = "Errata: Wright, \"Derivation of Equations of Motion for a Four Link Robotic Leg for Walking Vehicle\""

PREAMBLE = """\
Every entry of eq 18 as printed (H eq 21, B eq 22, A eq 23, G eq 24, the gravity-direction vector and
velocity products of eq 18, d eqs 25-39, inverse kinematics eq 43) evaluated over random parameter sets
(`LegParameters.random`), configurations and body motions, and compared with Pinocchio on
`robots/urdf/wright_leg.urdf.xacro` (free-flyer body). An entry is *ok* when it agrees to 1e-9 relative
to the largest entry of its matrix, *wrong* otherwise, *missing* when the paper prints nothing where the
reference is non-zero. `corrected` is the expression stridyn's `eom(form="corrected")` evaluates; it
agrees with Pinocchio to rounding (`corrected_max_abs_error` in the JSON). Symbols are the paper's
(eqs 19-20: S2 = sin q2, alpha11 = xC2 S2, beta11 = L2 S2, gamma11 = L3 S4, J1, K1, ...).

Conventions (see `docs/wright.md`): frames of eqs 11, 13, 15; the equations treat E3/e03 as the
vertical along gravity (the text says E2: see the "vertical axis" record); F_G in foot-frame components
(e41, e42, e43); d on the right-hand side. B columns 1-7 are the paper's products
(qd1^2, qd1qd2, qd1qd3, qd1qd4, qd2^2, qd2qd3, qd3^2); 8-10 are qd2qd4, qd3qd4, qd4^2, which the paper
omits."""

#: relative agreement that counts as "ok"
TOL = 1e-9
_CONFIGS_PER_SET = 4


def _samples(n_samples: int, seed: int, fixed: LegParameters | None = None):
    rng = np.random.default_rng(seed)
    for _ in range(n_samples):
        drawn = LegParameters.random(rng)  # drawn either way: the configurations follow the same stream
        params = drawn if fixed is None else fixed
        q = rng.uniform(-np.pi, np.pi, (_CONFIGS_PER_SET, 4))
        qd = rng.uniform(-3.0, 3.0, (_CONFIGS_PER_SET, 4))
        base = BaseMotion.random(rng)
        yield params, q, qd, base


def _text_vertical(params: LegParameters, q: np.ndarray, base: BaseMotion) -> np.ndarray:
    """Eq 18's gravity-direction components if gravity were along E2, as the text says (Pinocchio
    frames): shape (N, 3)."""
    wm = wright_model(params)
    model, data = wm.model, wm.model.createData()
    q_base, _, _ = base_state(wm, base)
    E2_world = wm.R_body_e0 @ np.array([0.0, 1.0, 0.0])  # R_wE = R_body_e0 (docs/wright.md)
    out = np.empty((q.shape[0], 3))
    for i, qi in enumerate(q):
        pin.framesForwardKinematics(model, data, np.concatenate([q_base, qi]))
        out[i] = P @ (data.oMf[wm.link1].rotation.T @ E2_world)
    return out


def errata(n_samples: int = 200, seed: int = 0, *, published: Mapping[str, str | None] | None = None,
           include_ik: bool = True, params: LegParameters | None = None) -> list[ErrataRecord]:
    """One record per published entry of eqs 18-24, 25-39 (and eq 43 if available).

    Args:
        n_samples: random parameter sets (each with 4 configurations and one body motion).
        seed: random seed.
        published: replace some published expressions (entry name -> expression) before comparing,
            e.g. to check that a planted typo is flagged; default: the paper's.
        include_ik: append the eq 43 records of ``stridyn.wright.ik_errata`` (if installed).
        params: evaluate every sample on this leg instead of random ones (configurations and body
            motions stay random): an entry that is wrong in general but right for ``params`` shows
            a coincidence of those parameters (``LegParameters.example`` has none).

    Returns:
        list of :class:`~stridyn.errata.ErrataRecord`.

    Raises:
        InputError: an unknown entry in ``published``; ``n_samples`` < 1 or ``seed`` < 0.
        ParameterError: ``params`` is not a :class:`LegParameters`.
    """
    n_samples, seed = check_sampling(n_samples, seed)
    if params is not None and not isinstance(params, LegParameters):
        from stridyn.errors import ParameterError

        raise ParameterError(f"params must be a LegParameters or None, got {type(params).__name__}: {params!r}",
                             params)
    pub = eqs.published_entries()
    if published:
        unknown = set(published) - set(pub)
        if unknown:
            from stridyn.errors import InputError

            raise InputError(f"unknown entries {sorted(unknown)}; known: {', '.join(pub)}", sorted(unknown))
        _check_expressions(published)
        pub.update(published)
    cor = eqs.corrected_entries()
    names = [e.name for e in eqs.ENTRIES]
    err_pub = dict.fromkeys(names, 0.0)
    rel_pub = dict.fromkeys(names, 0.0)
    err_cor = dict.fromkeys(names, 0.0)
    ref_max = dict.fromkeys(names, 0.0)
    d_err = np.zeros(4)
    d_rel = np.zeros(4)
    d_cor = np.zeros(4)
    d_rest = np.zeros(4)  # published d for a body at rest (the reference d is 0 there)
    unrepresented = 0.0  # Coriolis torque outside the paper's 7 products [N m]
    vertical_err = 0.0
    count = 0
    for leg, q, qd, base in _samples(n_samples, seed, params):
        count += q.shape[0]
        ref = reference_eom(leg, q, qd, base)
        ns = eqs.symbols(leg, q, base.euler)
        mats = {"H": ref.H, "B": ref.B, "G": ref.G, "A": ref.A, "gravity_direction": ref.gravity_direction}
        scale = {k: _nonzero(np.abs(v).reshape(len(q), -1).max(axis=1)) for k, v in mats.items()}
        for name in names:
            head, idx = eqs._parse(name)
            r = mats[head][(slice(None), *idx)]
            ref_max[name] = max(ref_max[name], float(np.abs(r).max()))
            for expr, errs in ((pub[name], err_pub), (cor[name], err_cor)):
                val = np.zeros(len(q)) if expr is None else eqs.evaluate(expr, ns, len(q))
                e = np.abs(val - r)
                errs[name] = max(errs[name], float(e.max()))
                if errs is err_pub:
                    rel_pub[name] = max(rel_pub[name], float((e / scale[head]).max()))
        d_scale = _nonzero(np.abs(ref.d).max(axis=1, keepdims=True))
        e = np.abs(eqs.disturbance_published(leg, q, qd, base) - ref.d)
        d_err, d_rel = np.maximum(d_err, e.max(axis=0)), np.maximum(d_rel, (e / d_scale).max(axis=0))
        d_cor = np.maximum(d_cor, np.abs(eqs.disturbance_corrected(leg, q, qd, base) - ref.d).max(axis=0))
        d_rest = np.maximum(d_rest, np.abs(eqs.disturbance_published(leg, q, qd, BaseMotion())).max(axis=0))
        unrepresented = max(unrepresented, float(np.abs(np.einsum("nij,nj->ni", ref.B[:, :, 7:],
                                                                   ref.products[:, 7:])).max()))
        vertical_err = max(vertical_err, float(np.abs(_text_vertical(leg, q, base) - ns_vector(ns, pub)).max()))

    records = []
    for entry in eqs.ENTRIES:
        name = entry.name
        text = pub[name]
        if text is None:  # a column the paper does not print: a record only if it is needed
            if ref_max[name] <= TOL * max(1.0, max(ref_max[n] for n in names if n.startswith(name[:2]))):
                continue
            status = "missing"
        else:
            status = "ok" if rel_pub[name] <= TOL else "wrong"
        shown = "(not printed)" if text is None else (text if entry.symbol in ("0", "-") else f"{entry.symbol} = {text}")
        corrected = shown if status == "ok" else (entry.correct if entry.symbol in ("0", "-")
                                                  else f"{entry.symbol} = {entry.correct}")
        evidence = {"equation": entry.eq, "samples": count, "max_rel_error": rel_pub[name],
                    "reference_max_abs": ref_max[name], "corrected_max_abs_error": err_cor[name]}
        if status != "ok" and entry.note and (published is None or name not in published):
            evidence["note"] = entry.note
        records.append(ErrataRecord(name, shown, status, corrected, err_pub[name], evidence))

    records.append(ErrataRecord(
        "products",
        ", ".join(_pair(p) for p in eqs.PRODUCTS_PUBLISHED),
        "missing" if unrepresented > 0 else "ok",
        ", ".join(_pair(p) for p in eqs.PRODUCTS_CORRECTED),
        unrepresented,
        {"equation": "18", "samples": count, "unit": "N m",
         "note": "the 7 products cannot represent the Coriolis torque: qd2qd4, qd3qd4 and qd4^2 terms appear in "
                 "rows 2 and 3 (max_abs_error = the torque they carry); corrected B has 10 columns"}))
    for i in range(4):
        records.append(ErrataRecord(
            f"d[{i + 1}]", eqs.D_PUBLISHED[f"d[{i + 1}]"], "ok" if d_rel[i] <= TOL else "wrong",
            eqs.D_PUBLISHED[f"d[{i + 1}]"] if d_rel[i] <= TOL else eqs.D_CORRECTION, float(d_err[i]),
            {"equation": "35-39", "samples": count, "max_rel_error": float(d_rel[i]),
             "corrected_max_abs_error": float(d_cor[i]), "unit": "N m",
             "published_max_abs_at_rest": float(d_rest[i]),
             **({"note": "uses p2 or p3: in eqs 28-29 the bracket of 2 w0 x (...) closes too early, so "
                         "Omega2 x xC2 etc. (velocities) are added to accelerations; eq 30 has it right"
                         + ("; the stray terms make d non-zero even for a body at rest" if d_rest[i] > 1e-9 else "")}
                if d_rel[i] > TOL else {})}))
    records.append(ErrataRecord(
        "vertical axis", "text: E2 is aligned with gravity", "wrong" if vertical_err > 1e-9 else "ok",
        "E3 is aligned with gravity (as eq 11's Euler sequence, eq 18's gravity vector and eq 43 use it)",
        vertical_err,
        {"equation": "text before eq 11", "samples": count,
         "note": "max_abs_error = difference between eq 18's gravity-direction vector and the components gravity "
                 "would have if it were along E2; with E3 along gravity the vector agrees with Pinocchio"}))
    if include_ik:
        records += _ik_records(n_samples, seed, params)
    return records


def _check_expressions(entries: Mapping[str, str | None]) -> None:
    """Parse replaced entries with the generic checker's parser: a syntax error or an unknown symbol is an
    InputError naming the entry, not a Python error from inside the evaluation."""
    import sympy as sp

    from stridyn.symbolic.check import parse_expression

    names = {**eqs.sympy_symbols(), **{k: sp.Symbol(k, real=True) for k in
                                       ("sin_theta", "cos_theta", "sin_phi", "cos_phi")}}
    for name, expr in entries.items():
        if expr is not None:
            parse_expression(expr, f"entry {name}", names)


def ns_vector(ns, pub) -> np.ndarray:
    """The gravity-direction vector of eq 18 from the (possibly replaced) published entries, (N, 3)."""
    n = len(ns["C2"])
    return np.stack([eqs.evaluate(pub[f"gravity_direction[{i}]"], ns, n) for i in (1, 2, 3)], axis=1)


def _nonzero(scale: np.ndarray) -> np.ndarray:
    """Relative-error denominators: an all-zero reference compares absolutely."""
    return np.where(scale > 0, scale, 1.0)


def _pair(p: tuple[int, int]) -> str:
    j, k = p
    return f"qd{j}^2" if j == k else f"qd{j} qd{k}"


def _ik_records(n_samples: int, seed: int, params: LegParameters | None) -> list[ErrataRecord]:
    for mod in ("stridyn.wright.kinematics", "stridyn.wright.ik_errata"):
        try:
            fn = getattr(importlib.import_module(mod), "ik_errata_records", None)
        except ImportError:
            continue
        if fn is not None:
            return list(fn(n_samples, seed) if params is None else fn(n_samples, seed, params=params))
    return []


def generator_table(form: str = "published", params: LegParameters | None = None) -> tuple[dict, dict]:
    """Wright's H, B and A entries as a table for :func:`stridyn.symbolic.check` on the Xacro leg (root
    ``e0``, tip ``foot``): entry names in the generator's layout (B's columns in its product order) and
    definitions for the paper's symbols (parameter values of ``params``, S*/C* of eq 19, eqs 19-20).

    G (against eq 18's gravity direction in link-1 components) and d (vector algebra) have no entry of
    the generator's layout; they stay with :func:`errata`.

    Args:
        form: ``"published"`` or ``"corrected"``.
        params: leg parameters (default: ``LegParameters.example()``, the Xacro's defaults).

    Returns:
        (entries, definitions); entries the paper does not print are left out (``check`` reports them
        missing where they are not zero).
    """
    from stridyn._validation import check_option
    from stridyn.wright.generated import ROOT, TIP  # noqa: F401 - the chain the table is written for

    form = check_option(form, "form", eqs.FORMS)
    params = LegParameters.example() if params is None else params
    pairs = [(j, k) for j in range(1, 5) for k in range(j, 5)]  # the generator's product order
    definitions = {}
    for i in range(4):
        definitions[f"L{i + 1}"] = repr(float(params.L[i]))
        definitions[f"xC{i + 1}"] = repr(float(params.xc[i]))
        definitions[f"m{i + 1}"] = repr(float(params.m[i]))
        for j, ax in enumerate(("11", "22", "33")):
            definitions[f"I{i + 1}_{ax}"] = repr(float(params.inertia[i, j]))
    for name, idx in eqs.ANGLES.items():
        angle = " + ".join(f"q{i}" for i in idx)
        definitions[f"S{name}"], definitions[f"C{name}"] = f"sin({angle})", f"cos({angle})"
    definitions.update(eqs.SHORTHAND)
    entries = {}
    for e in eqs.ENTRIES:
        head, idx = eqs._parse(e.name)
        text = e.published if form == "published" else e.correct
        if head not in ("H", "B", "A") or text is None:
            continue
        if head == "B":
            name = f"B[{idx[0] + 1},{pairs.index(eqs.PRODUCTS_CORRECTED[idx[1]]) + 1}]"
        else:
            name = e.name
        entries[name] = text
    return entries, definitions
