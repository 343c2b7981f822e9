"""``stridyn generate SOURCE --tip FRAME`` and ``stridyn check-eom TABLE --source S --tip F``: closed-form
equations of motion of a leg, and a hand-derived table checked against them (exit 1 on a wrong entry)."""

from __future__ import annotations

from stridyn.cli._common import add_progress_argument, output_file, output_name, progress_on

from stridyn.cli._common import XACRO_NOTE


def register(sub) -> None:
    """Add the ``generate`` and ``check-eom`` sub-commands to the ``stridyn`` parser."""
    p = sub.add_parser("generate", help="derive a leg's equations of motion in closed form and compile them",
                       description="Derive H, B, G, A and d of the chain from the body (root) to a tip frame in "
                                   "closed form, compile them, compare with Pinocchio at random states (body "
                                   "moving and tilted) and print the joints, the generation time, the entry count "
                                   "and the largest relative error. A new chain costs its derivation and numba "
                                   "compilation once (measured on 2 cores: Wright's leg 1 s + 16 s, up to minutes "
                                   "for a 6-joint arm); both are cached on disk, so a second run takes seconds.")
    p.add_argument("source", help="bundled robot (wright, strider), example-robot-data robot (solo12, anymal, ...) "
                                  f"or URDF/Xacro path; {XACRO_NOTE}")
    p.add_argument("--tip", required=True, metavar="FRAME", help="frame at the end of the leg (required)")
    p.add_argument("--root", metavar="FRAME", help="frame whose motion is prescribed, any frame above the tip "
                                                   "(default: the free-flyer body)")
    add_hold_argument(p)
    p.add_argument("--parameters", choices=("numeric", "symbolic"), default="numeric",
                   help="substitute the description's numbers, or keep them as symbols (default: numeric)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="write a standalone Python module here, its folder created if missing; a path ending in "
                        "/ is a folder to write SOURCE_TIP.py into (default: none)")
    p.add_argument("--latex", metavar="FILE",
                   help="write every entry as a LaTeX line here, as for -o (SOURCE_TIP.tex) (default: none)")
    p.add_argument("--shorthand", action="store_true",
                   help="write --latex in the printed form: s234 = sin(q2 + q3 + q4) shorthand, factored, common "
                        "parts u1, u2, ... defined once (default: off, the readable entries)")
    p.add_argument("--samples", type=int, default=20, metavar="N",
                   help="random states compared with Pinocchio (default: 20)")
    add_progress_argument(p)
    p.set_defaults(func=run_generate)

    c = sub.add_parser("check-eom", help="check a hand-derived table of equation-of-motion entries",
                       description="Compare every entry of TABLE with Pinocchio at random states and print an "
                                   "errata table; exit 1 when an entry is wrong or missing. TABLE is text with one "
                                   "NAME = EXPRESSION per line (H[1,1] = ..., B[2,3] = ..., G[1,2] = ..., "
                                   "A[3,1] = ..., d[2] = ...; other names are definitions, applied in order) or "
                                   "JSON with 'entries' and 'definitions'. Symbols: q1..qn, qd1..qdn, omega_x.., "
                                   "alpha_x.., accel_x...")
    c.add_argument("table", help="entry table file (.txt or .json); its expressions are read as arithmetic "
                                 "(numbers, symbols, + - * / **, sin, cos, ...), never run")
    c.add_argument("--source", required=True, help=f"robot, as for 'stridyn generate'; {XACRO_NOTE} (required)")
    c.add_argument("--tip", required=True, metavar="FRAME", help="frame at the end of the leg (required)")
    c.add_argument("--root", metavar="FRAME", help="root frame (default: the free-flyer body)")
    add_hold_argument(c)
    c.add_argument("--samples", type=int, default=20, metavar="N", help="random states (default: 20)")
    c.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    c.add_argument("--json", metavar="FILE",
                   help="also write the records as JSON here, its folder created if missing; a path ending in / "
                        "is a folder to write TABLE.json into (default: none)")
    c.set_defaults(func=run_check)


def add_hold_argument(parser) -> None:
    """``--hold JOINT=VALUE`` (repeatable), read by :func:`parse_hold`: the same option on every chain command."""
    parser.add_argument("--hold", action="append", default=[], metavar="JOINT=VALUE",
                        help="hold a joint on a branch off the chain (fingers, a wrist beyond the tip) at VALUE, in "
                             "rad (revolute, continuous) or m (prismatic); repeatable; their bodies are lumped into "
                             "the chain's (default: every held joint at the model's neutral, 0)")


def run_generate(args) -> int:
    """Derive, compile, compare; print the summary."""
    import sys
    import time

    from stridyn.errors import InputError
    from stridyn.symbolic import derive
    from stridyn.symbolic.table_check import random_states
    from stridyn.symbolic.reference import reference, relative_errors

    if args.samples < 1:
        raise InputError(f"--samples must be >= 1, got {args.samples}", args.samples)
    # the one output rule: paths resolved and folders made before the derivation (which can take minutes)
    python_path = (output_file(args.output, "--output", default_name=output_name(args.source, ".py", args.tip))
                   if args.output else None)
    latex_path = (output_file(args.latex, "--latex", default_name=output_name(args.source, ".tex", args.tip))
                  if args.latex else None)
    from tqdm import tqdm

    print(f"generate: derive {args.source} to {args.tip} ({args.parameters} parameters), compile, compare with "
          f"Pinocchio at {args.samples} states (a chain seen before loads from the cache)", flush=True)
    bar = tqdm(total=3, desc="generate", unit="step", file=sys.stderr, disable=not progress_on(args), leave=False)
    bar.set_postfix_str("derive (sympy)")
    der = derive(args.source, args.tip, root=args.root, parameters=args.parameters, hold=parse_hold(args.hold))
    entries = der.structure()  # entry -> recursion value: zeros known without building closed forms
    nonzero = sum(1 for v in entries.values() if v != 0)
    bar.update()
    bar.set_postfix_str("compile (numba)")
    t0 = time.perf_counter()
    f = der.compile()
    q, qd, base = random_states(der, args.samples, 0)
    out = f(q, qd, base)
    first = time.perf_counter() - t0
    bar.update()
    bar.set_postfix_str("compare with Pinocchio")
    errors = relative_errors(out, reference(der.chain, q, qd, base))
    bar.update()
    bar.close()
    print(f"{der.chain.description.name}: {der.chain.root} -> {der.chain.tip}, {der.n} joints "
          f"({', '.join(f'{j.name} ({j.kind})' for j in der.chain.joints)})")
    if der.chain.hold:
        print(f"held: {', '.join(f'{k} = {v:g}' for k, v in der.chain.hold.items())} (rad or m)")
    print(f"generation: {der.seconds:.2f} s ({args.parameters} parameters); compile or load + first call: {first:.2f} s")
    print(f"entries: {len(entries)} ({nonzero} non-zero) in H, B ({len(der.products)} velocity products), G, A, d")
    if der.parameters:
        print(f"parameters: {', '.join(str(s) for s in der.parameters)}")
    worst = max(errors, key=errors.get)
    print(f"max relative error vs Pinocchio over {args.samples} states (body moving and tilted): "
          f"{errors[worst]:.2e} ({worst})")
    if python_path is not None:
        print(f"wrote {der.to_python(python_path)}")
    if latex_path is not None:
        latex_path.write_text(der.to_latex(shorthand=args.shorthand))
        print(f"wrote {latex_path}")
    return 0


def parse_hold(items: list[str]) -> dict[str, float]:
    """``["JOINT=VALUE", ...]`` -> ``{joint: value}``; the value is a plain decimal number.

    Raises:
        InputError: an item without ``=``, a value that is not a finite number, a joint given twice.
    """
    import math

    from stridyn.errors import InputError

    out: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not sep or not name or not math.isfinite(value):
            raise InputError(f"--hold takes JOINT=VALUE with VALUE a finite number in rad or m, got {item!r}", item)
        if name in out:
            raise InputError(f"--hold names joint {name!r} twice", name)
        out[name] = value
    return out


def run_check(args) -> int:
    """Check the table; 1 if any entry is wrong or missing."""
    import json

    from stridyn.errata import format_table, summary
    from stridyn.symbolic.table_check import check, read_table

    json_path = (output_file(args.json, "--json", default_name=output_name(args.table, ".json"))
                 if args.json else None)
    entries, definitions = read_table(args.table)
    records = check(entries, args.source, args.tip, root=args.root, hold=parse_hold(args.hold),
                    definitions=definitions, samples=args.samples, seed=args.seed)
    print(format_table(records))
    if json_path is not None:
        json_path.write_text(json.dumps({"summary": summary(records), "records": [r.to_dict() for r in records]},
                                              indent=2) + "\n")
        print(f"wrote {json_path}")
    return 1 if any(r.status != "ok" for r in records) else 0
