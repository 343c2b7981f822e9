"""Errata of Wright's four-link-leg paper, computed by comparing every published entry with Pinocchio.

Each entry of H, B, G, A (eqs 21-24), the gravity-direction vector and the velocity-product basis of
eq 18, and each d_i (eqs 25-39) is evaluated as printed over random parameter sets, configurations and
body motions, and compared with Pinocchio on the Xacro leg of each parameter set; the corrected
expression is checked the same way. H, B, G, A and d are an entry table of the generic checker
(:func:`stridyn.symbolic.check` on the leg from ``e0`` to ``foot`` with symbolic parameters, fed
these states): the paper's conventions are mapped explicitly — B's columns by name into the
generator's product order, G by the checker's ``gravity_axes`` (eq 18 takes gravity along e13, e11,
e12 of link 1), the paper's parameters as the Xacro leg's parameter symbols, d (eqs 25-39, vector
algebra rather than entries) as code entries; the body motion is in e0 components and d on the
right-hand side in both. Eq 18's gravity-direction vector, the product basis and the vertical axis
have no place in the generator's layout and are compared here. The inverse-kinematics lines (eq 43)
come from ``stridyn.wright.ik_errata`` when it is installed.
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from stridyn.errata import ErrataRecord, check_sampling
from stridyn.wright import equations as eqs
from stridyn.wright.model import DOWN, base_state, wright_model
from stridyn.wright.params import BaseMotion, LegParameters
from stridyn.wright.reference import P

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


def _gravity_directions(params: LegParameters, q: np.ndarray, base: BaseMotion) -> tuple[np.ndarray, np.ndarray]:
    """Eq 18's gravity-direction components from Pinocchio's link-1 frame: with gravity along the world's
    vertical (E3, as the equations use it) and along E2 (as the text says), both (N, 3)."""
    wm = wright_model(params)
    model, data = wm.model, wm.model.createData()
    q_base, _, _ = base_state(wm, base)
    E2_world = wm.R_body_e0 @ np.array([0.0, 1.0, 0.0])  # R_wE = R_body_e0 (docs/wright.md)
    actual, text = np.empty((q.shape[0], 3)), np.empty((q.shape[0], 3))
    for i, qi in enumerate(q):
        pin.framesForwardKinematics(model, data, np.concatenate([q_base, qi]))
        R_w1 = data.oMf[wm.link1].rotation
        actual[i], text[i] = P @ (R_w1.T @ DOWN), P @ (R_w1.T @ E2_world)
    return actual, text


#: eq 18's gravity components along e13, e11, e12 (eq 13: e11 = e03, e12 = -S1 e01 + C1 e02,
#: e13 = -C1 e01 - S1 e02), as vectors in e0 components: the checker's ``gravity_axes`` for Wright's G
GRAVITY_AXES = (("-cos(q1)", "-sin(q1)", "0"), ("0", "0", "1"), ("-sin(q1)", "cos(q1)", "0"))


def _leg_states(n_samples: int, seed: int, params: LegParameters | None):
    """The errata's sampling, each parameter set with Pinocchio's reference on its Xacro leg (root e0, tip
    foot; body motion in e0 components): (LegParameters, q, qd, BaseMotion, symbolic.table_check.Samples)."""
    from stridyn.symbolic import BaseState, load_chain
    from stridyn.symbolic.table_check import Samples
    from stridyn.symbolic.reference import reference
    from stridyn.symbolic.xacro_args import xacro_parameters
    from stridyn.wright.generated import ROOT, TIP

    mapping = xacro_parameters("wright", TIP, root=ROOT)  # generator symbol -> (Xacro argument, sign)
    for leg, q, qd, base in _samples(n_samples, seed, params):
        wm = wright_model(leg)
        over = leg.xacro_overrides()
        state = BaseState(eqs._world_e0(base, wm.R_body_e0), base.omega, base.alpha, base.accel)
        ref = reference(load_chain(wm.description, TIP, root=ROOT), q, qd, state, with_B=True)
        values = {name: sign * float(over[arg]) for name, (arg, sign) in mapping.items()}
        yield leg, q, qd, base, Samples(q, qd, state, ref, values, context=(leg, base))


def _d_entries(form: str) -> dict:
    """d_1..d_4 of eqs 25-39 (vector algebra, not entry expressions) as code entries of the checker."""
    fn = eqs.disturbance_published if form == "published" else eqs.disturbance_corrected

    def entry(i):
        def d(st):
            leg, base = st.context
            return fn(leg, st.q, st.qd, base)[:, i]
        d.__doc__ = f"d[{i + 1}] of eqs 25-39 ({form})"
        return d
    return {f"d[{i + 1}]": entry(i) for i in range(4)}


@functools.lru_cache(maxsize=1)
def _symbolic_leg():
    from stridyn.symbolic import derive
    from stridyn.wright.generated import ROOT, TIP

    return derive("wright", TIP, root=ROOT, parameters="symbolic")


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
    # what eq 18's vector is evaluated from: the paper's texts, a caller's replacements as parsed trees
    evaluated = {**pub, **eqs.parsed_entries({k: v for k, v in (published or {}).items()
                                              if k.startswith("gravity_direction")})}
    cor = eqs.corrected_entries()
    names = [e.name for e in eqs.ENTRIES]
    vector = [n for n in names if n.startswith("gravity_direction")]  # eq 18's vector: not a matrix entry
    err_pub, rel_pub, err_cor, ref_max = (dict.fromkeys(vector, 0.0) for _ in range(4))
    d_rest = np.zeros(4)  # published d for a body at rest (the reference d is 0 there)
    unrepresented = 0.0  # Coriolis torque outside the paper's 7 products [N m]
    vertical_err = 0.0
    der = _symbolic_leg()
    extra = [der.products.index(p) for p in eqs.PRODUCTS_CORRECTED[len(eqs.PRODUCTS_PUBLISHED):]]
    states = []
    for leg, q, qd, base, st in _leg_states(n_samples, seed, params):
        states.append(st)
        ref = st.reference
        ns = eqs.symbols(leg, q, base.euler)
        gdir, text_dir = _gravity_directions(leg, q, base)
        scale = _nonzero(np.abs(gdir).max(axis=1))
        for name in vector:
            r = gdir[:, eqs._parse(name)[1][0]]
            ref_max[name] = max(ref_max[name], float(np.abs(r).max()))
            for expr, errs in ((evaluated[name], err_pub), (cor[name], err_cor)):
                e = np.abs((np.zeros(len(q)) if expr is None else eqs.evaluate(expr, ns, len(q))) - r)
                errs[name] = max(errs[name], float(e.max()))
                if errs is err_pub:
                    rel_pub[name] = max(rel_pub[name], float((e / scale).max()))
        d_rest = np.maximum(d_rest, np.abs(eqs.disturbance_published(leg, q, qd, BaseMotion())).max(axis=0))
        products = np.stack([qd[:, der.products[c][0] - 1] * qd[:, der.products[c][1] - 1] for c in extra], 1)
        unrepresented = max(unrepresented, float(np.abs(np.einsum("nij,nj->ni", ref.B[:, :, extra], products)).max()))
        vertical_err = max(vertical_err, float(np.abs(text_dir - ns_vector(ns, evaluated)).max()))
    count = sum(st.q.shape[0] for st in states)

    # H, B, G, A and d: the generic checker, published and corrected tables on the same states
    from stridyn.symbolic.table_check import check  # sympy and numba: imported when the errata are computed
    from stridyn.wright.generated import ROOT, TIP

    checked, definitions = {}, _definitions("symbolic")
    for texts, form in ((pub, "published"), (cor, "corrected")):
        recs = check({**_generator_entries(texts), **_d_entries(form)}, "wright", TIP, root=ROOT,
                     definitions=definitions, derivation=der, gravity_axes=GRAVITY_AXES, states=states, tol=TOL)
        checked[form] = {_paper_name(r.entry): r for r in recs}
    d_err = np.array([checked["published"][f"d[{i + 1}]"].max_abs_error for i in range(4)])
    d_rel = np.array([checked["published"][f"d[{i + 1}]"].evidence["max_rel_error"] for i in range(4)])
    d_cor = np.array([checked["corrected"][f"d[{i + 1}]"].max_abs_error for i in range(4)])
    for name in names:
        if name in vector:
            continue
        r_pub, r_cor = checked["published"].get(name), checked["corrected"][name]
        ref_max[name] = r_cor.evidence["reference_max_abs"]
        err_cor[name] = r_cor.max_abs_error
        if r_pub is None:  # not printed and zero everywhere (relative to its matrix)
            err_pub[name] = rel_pub[name] = None
        else:
            err_pub[name], rel_pub[name] = r_pub.max_abs_error, r_pub.evidence["max_rel_error"]

    records = []
    for entry in eqs.ENTRIES:
        name = entry.name
        text = pub[name]
        if text is None:  # a column the paper does not print: a record only if it is needed
            if rel_pub[name] is None:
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

    from stridyn.symbolic.table_check import parse_expression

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


#: the generator's velocity products (1-based pairs j <= k, its column order of B)
_PAIRS = tuple((j, k) for j in range(1, 5) for k in range(j, 5))


def _generator_name(name: str) -> str:
    """An entry's name in the generator's layout: B's column is the generator's product column."""
    head, idx = eqs._parse(name)
    return f"B[{idx[0] + 1},{_PAIRS.index(eqs.PRODUCTS_CORRECTED[idx[1]]) + 1}]" if head == "B" else name


def _paper_name(name: str) -> str:
    """The inverse of :func:`_generator_name`."""
    head, _, rest = name.partition("[")
    if head != "B":
        return name
    i, c = (int(x) for x in rest.rstrip("]").split(","))
    return f"B[{i},{eqs.PRODUCTS_CORRECTED.index(_PAIRS[c - 1]) + 1}]"


def _generator_entries(texts: Mapping[str, str | None], heads: str = "HBGA") -> dict[str, str]:
    """The entries of ``texts`` (paper names) of the matrices ``heads`` in the generator's layout; unprinted
    (None) ones left out."""
    return {_generator_name(e.name): texts[e.name] for e in eqs.ENTRIES
            if eqs._parse(e.name)[0] in heads and texts[e.name] is not None}


def _definitions(params: LegParameters | str) -> dict[str, str]:
    """The paper's symbols for the checker: parameters as numbers (``params``) or, for ``"symbolic"``, as
    the Xacro leg's parameter symbols (``L2`` is ``px3``, ...); S*/C* of eq 19; eqs 19-20."""
    if params == "symbolic":
        from stridyn.symbolic.xacro_args import xacro_parameters
        from stridyn.wright.generated import ROOT, TIP

        by_arg = {arg: (name, sign) for name, (arg, sign) in xacro_parameters("wright", TIP, root=ROOT).items()}
        value = {}
        for arg, (name, sign) in by_arg.items():
            value[arg] = name if float(sign) == 1.0 else f"({sign})*{name}"
    else:
        value = {}
        for i in range(4):
            value[f"L{i + 1}"], value[f"xc{i + 1}"] = repr(float(params.L[i])), repr(float(params.xc[i]))
            value[f"m{i + 1}"] = repr(float(params.m[i]))
            for j, ax in enumerate(("11", "22", "33")):
                value[f"I{i + 1}_{ax}"] = repr(float(params.inertia[i, j]))
    definitions = {}
    for i in range(1, 5):
        for paper, arg in ((f"L{i}", f"L{i}"), (f"xC{i}", f"xc{i}"), (f"m{i}", f"m{i}"),
                           *((f"I{i}_{ax}", f"I{i}_{ax}") for ax in ("11", "22", "33"))):
            if value[arg] != paper:  # m1 is the symbolic leg's own m1
                definitions[paper] = value[arg]
    for name, idx in eqs.ANGLES.items():
        angle = " + ".join(f"q{i}" for i in idx)
        definitions[f"S{name}"], definitions[f"C{name}"] = f"sin({angle})", f"cos({angle})"
    definitions.update(eqs.SHORTHAND)
    return definitions


def generator_table(form: str = "published", params: LegParameters | None = None, *,
                    with_G: bool = False) -> tuple[dict, dict]:
    """Wright's H, B and A (and G) entries as a table for :func:`stridyn.symbolic.check` on the Xacro leg
    (root ``e0``, tip ``foot``): entry names in the generator's layout (B's columns in its product order)
    and definitions for the paper's symbols (parameter values of ``params``, S*/C* of eq 19, eqs 19-20).
    :func:`errata` checks the same table, G included, with symbolic parameters over random legs.

    G is eq 24's, against eq 18's gravity components along e13, e11, e12 of link 1: check it with
    ``gravity_axes=GRAVITY_AXES``. d (vector algebra) and eq 18's gravity-direction vector have no entry
    of the generator's layout; :func:`errata` compares them itself.

    Args:
        form: ``"published"`` or ``"corrected"``.
        params: leg parameters (default: ``LegParameters.example()``, the Xacro's defaults).
        with_G: include eq 24's G entries.

    Returns:
        (entries, definitions); entries the paper does not print are left out (``check`` reports them
        missing where they are not zero).
    """
    from stridyn._validation import check_option

    form = check_option(form, "form", eqs.FORMS)
    params = LegParameters.example() if params is None else params
    texts = eqs.published_entries() if form == "published" else eqs.corrected_entries()
    return _generator_entries(texts, "HBGA" if with_G else "HBA"), _definitions(params)
