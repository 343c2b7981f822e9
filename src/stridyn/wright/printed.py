"""Wright's eqs 21-24 as the generator prints them, beside the paper's, with their operation counts.

The leg derived from its Xacro with symbolic parameters (:mod:`stridyn.wright.generated`'s root and
tip) is put in the paper's layout (B's columns in :data:`equations.PRODUCTS_CORRECTED`, G against eq
18's gravity axes e13, e11, e12) and printed by :mod:`stridyn.symbolic.shorthand`. Sizes are sympy's
``count_ops`` of each entry, the same way for both sides: the paper's entries with its shorthand (eqs
19-20: alpha, beta, gamma, J, K and S*, C*) as symbols, the generated ones with theirs (s*, c* and the
common parts u*, shared by the four matrices as the paper's are) as symbols; the definitions are counted
apart. docs/symbolic.md's table is
:func:`count_table` (a test compares them).
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from stridyn.symbolic import derive, readable
from stridyn.symbolic.shorthand import Printed, printed
from stridyn.symbolic.xacro_args import xacro_parameters
from stridyn.wright import equations as eqs
from stridyn.wright.generated import ROOT, TIP

MATRICES = (("H", "eq 21, 10 entries"), ("B", "eq 22, 40 entries, 10 products"),
            ("G", "eq 24, 12 entries, eq 18's gravity axes"), ("A", "eq 23, 12 entries"))
_PAPER_ATOMS = ("I1_11", "I2_11", "I2_22", "I3_11", "I3_22", "I3_33", "I2_33", "I4_11", "I4_22", "I4_33", "L2",
                "L3", "L4", "m2", "m3", "m4", "xC2", "xC3", "xC4", *(f"{k}{a}" for a in eqs.ANGLES for k in "SC"))


@lru_cache(maxsize=1)
def derivation():
    """The leg, root e0 to the foot, symbolic parameters (Xacro argument symbols ``px3``, ``cx2``, ...)."""
    return derive("wright", TIP, root=ROOT, parameters="symbolic")


@lru_cache(maxsize=1)
def generated_entries() -> dict[str, sp.Expr]:
    """H, B, G, A in the paper's names and layout (``"B[2,6]"`` is the product qd2 qd3 of eq 22), each
    written with the grouped constants in the readable trigonometric form (sums of angles, no shorthand)."""
    der = derivation()
    q = der.q
    c1, s1 = sp.cos(q[0]), sp.sin(q[0])
    M = sp.Matrix([[-c1, 0, -s1], [-s1, 0, c1], [0, 1, 0]])  # e13, e11, e12 in e0 components (eq 13)
    perm = [der.products.index(p) for p in eqs.PRODUCTS_CORRECTED]
    shown = {}
    for i in range(4):
        for j in range(i, 4):
            shown[f"H[{i + 1},{j + 1}]"] = der.entry(f"H[{i + 1},{j + 1}]", simplify=True)
        for c in range(10):
            shown[f"B[{i + 1},{c + 1}]"] = der.entry(f"B[{i + 1},{perm[c] + 1}]", simplify=True)
        G = [der.entry(f"G[{i + 1},{a + 1}]", simplify=True) for a in range(3)]
        for a in range(3):
            shown[f"G[{i + 1},{a + 1}]"] = readable.readable_expr(sum(G[b] * M[b, a] for b in range(3)), der)
            shown[f"A[{i + 1},{a + 1}]"] = der.entry(f"A[{i + 1},{a + 1}]", simplify=True)
    return shown


@lru_cache(maxsize=1)
def printed_entries() -> Printed:
    """:func:`generated_entries` printed with shorthand, factored, common parts named once across H, B, G,
    A (``common="all"``: the paper's alpha, beta, gamma serve all four matrices too)."""
    return printed(derivation(), exprs=generated_entries(), common="all")


def to_paper(expr: sp.Expr) -> sp.Expr:
    """An expression in the derivation's symbols (grouped constants allowed) in the paper's symbols
    (``px3`` -> L2, ``cx2`` -> xC2, ..., the Xacro's signs applied), for a comparison with eqs 21-24."""
    der = derivation()
    ns = eqs.sympy_symbols()
    paper = {"xc1": "xC1", "xc2": "xC2", "xc3": "xC3", "xc4": "xC4"}
    to = {sp.Symbol(n, real=True): s * ns.get(paper.get(a, a), sp.Symbol(a, real=True))
          for n, (a, s) in xacro_parameters("wright", TIP, root=ROOT).items()}
    return expr.xreplace(readable.grouped_constants(der).substitution()).xreplace(to)


def paper_operations(name: str) -> tuple[int, int]:
    """``count_ops`` of the corrected entry as the paper prints it (the eq 19-20 shorthand and S*, C* as
    symbols) and with that shorthand written out (sines and cosines of the sums of angles)."""
    text = eqs.ENTRY[name].correct
    atoms = {n: sp.Symbol(n) for n in (*_PAPER_ATOMS, *eqs.SHORTHAND)}
    return (int(sp.count_ops(sp.sympify(text, locals=atoms))),
            int(sp.count_ops(sp.sympify(text, locals=eqs.sympy_symbols()))))


def paper_definition_operations() -> dict[str, int]:
    """``count_ops`` of the paper's definitions the entries of :data:`MATRICES` use: ``"shorthand"``
    (eqs 19-20, S*, C* as symbols) and ``"trig"`` (each S*, C* as the sine or cosine of its sum)."""
    atoms = {n: sp.Symbol(n) for n in (*_PAPER_ATOMS, *eqs.SHORTHAND)}
    used = set()
    todo = [sp.sympify(eqs.ENTRY[n].correct, locals=atoms) for n in generated_entries()]
    while todo:
        for s in todo.pop().free_symbols:
            if s.name not in used:
                used.add(s.name)
                if s.name in eqs.SHORTHAND:
                    todo.append(sp.sympify(eqs.SHORTHAND[s.name], locals=atoms))
    ns = eqs.sympy_symbols()
    return {"shorthand": sum(int(sp.count_ops(sp.sympify(eqs.SHORTHAND[n], locals=atoms)))
                             for n in eqs.SHORTHAND if n in used),
            "trig": sum(int(sp.count_ops(ns[n])) for n in sorted(used) if n[0] in "SC" and n[1:] in eqs.ANGLES)}


def operation_counts() -> dict[str, dict[str, int]]:
    """Per matrix (H, B, G, A): ``printed`` (generated, :func:`printed_entries`), ``paper`` (as printed),
    ``shorthand`` (generated, printed without common parts), ``grouped`` (generated,
    :func:`generated_entries`), ``written`` (paper, shorthand written out), ``raw`` (generated, as
    derived: the derivation's own entries)."""
    der = derivation()
    p, shown = printed_entries(), generated_entries()
    ops = p.operation_counts()
    alone = printed(der, exprs=shown, common=None).operation_counts()
    out = {}
    for head, _ in MATRICES:
        names = [n for n in shown if n.startswith(head + "[")]
        paper = [paper_operations(n) for n in names]
        out[head] = {"printed": sum(ops[n] for n in names), "paper": sum(a for a, _ in paper),
                     "shorthand": sum(alone[n] for n in names),
                     "grouped": sum(int(sp.count_ops(shown[n])) for n in names),
                     "written": sum(b for _, b in paper),
                     "raw": sum(int(sp.count_ops(e)) for n, e in der.entries().items() if n.startswith(head + "["))}
    return out


def longer_than_the_paper() -> dict[str, tuple[int, int]]:
    """Entries whose printed form has more operations than the paper's: name -> (generated, paper)."""
    ops = printed_entries().operation_counts()
    return {n: (ops[n], paper_operations(n)[0]) for n in ops if ops[n] > paper_operations(n)[0]}


def count_table() -> str:
    """The markdown table of docs/symbolic.md: :func:`operation_counts` and the definitions, one row each,
    and the entries that stay longer than the paper's."""
    counts = operation_counts()
    p = printed_entries()
    ours, theirs = p.definition_counts(), paper_definition_operations()
    rows = ["| Wright's leg (`sympy.count_ops`, summed over the matrix) | generated, printed (shorthand, "
            "common parts) | corrected eqs 21-24 as printed (shorthand as symbols) | generated, shorthand, no "
            "common parts | generated, grouped constants, no shorthand | corrected, shorthand written out | "
            "generated, as derived |",
            "|---|---|---|---|---|---|---|"]
    for head, what in MATRICES:
        c = counts[head]
        raw = f"{c['raw']:,}".replace(",", " ")
        rows.append(f"| {head} ({what}) | {c['printed']} | {c['paper']} | {c['shorthand']} | {c['grouped']} | "
                    f"{c['written']} | {raw} |")
    rows.append(f"| definitions: sines and cosines of sums | {ours['trig']} ({len(p.trig)} symbols) | "
                f"{theirs['trig']} | {ours['trig']} | | | |")
    rows.append(f"| definitions: common parts u1..u{len(p.common)} / eqs 19-20 | {ours['common']} | "
                f"{theirs['shorthand']} | 0 | | | |")
    total = (sum(c["printed"] for c in counts.values()) + ours["trig"] + ours["common"],
             sum(c["paper"] for c in counts.values()) + theirs["trig"] + theirs["shorthand"],
             sum(c["shorthand"] for c in counts.values()) + ours["trig"])
    rows.append(f"| total: entries and definitions | {total[0]} | {total[1]} | {total[2]} | | | |")
    longer = longer_than_the_paper()
    note = ", ".join(f"{n} ({a} against {b})" for n, (a, b) in longer.items())
    return "\n".join(rows) + f"\n\nLonger than the paper's, entry by entry: {note or 'none'}.\n"


__all__ = ["MATRICES", "count_table", "derivation", "generated_entries", "longer_than_the_paper",
           "operation_counts", "paper_definition_operations", "paper_operations", "printed_entries", "to_paper"]
