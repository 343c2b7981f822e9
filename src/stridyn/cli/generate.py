"""``stridyn generate SOURCE --tip FRAME`` and ``stridyn check-eom TABLE --source S --tip F``: closed-form
equations of motion of a leg, and a hand-derived table checked against them (exit 1 on a wrong entry)."""

from __future__ import annotations

from pathlib import Path


def register(sub) -> None:
    """Add the ``generate`` and ``check-eom`` sub-commands to the ``stridyn`` parser."""
    p = sub.add_parser("generate", help="derive a leg's equations of motion in closed form and compile them",
                       description="Derive H, B, G, A and d of the chain from the body (root) to a tip frame in "
                                   "closed form, compile them, compare with Pinocchio at random states (body "
                                   "moving and tilted) and print the joints, the generation time, the entry count "
                                   "and the largest relative error.")
    p.add_argument("source", help="bundled robot (wright, strider), example-robot-data robot (solo12, anymal, ...) "
                                  "or URDF/Xacro path")
    p.add_argument("--tip", required=True, metavar="FRAME", help="frame at the end of the leg (required)")
    p.add_argument("--root", metavar="FRAME", help="frame whose motion is prescribed (default: the free-flyer body)")
    p.add_argument("--parameters", choices=("numeric", "symbolic"), default="numeric",
                   help="substitute the description's numbers, or keep them as symbols (default: numeric)")
    p.add_argument("-o", "--output", metavar="FILE", help="write a standalone Python module here (default: none)")
    p.add_argument("--latex", metavar="FILE", help="write every entry as a LaTeX line here (default: none)")
    p.add_argument("--samples", type=int, default=20, metavar="N",
                   help="random states compared with Pinocchio (default: 20)")
    p.set_defaults(func=run_generate)

    c = sub.add_parser("check-eom", help="check a hand-derived table of equation-of-motion entries",
                       description="Compare every entry of TABLE with Pinocchio at random states and print an "
                                   "errata table; exit 1 when an entry is wrong or missing. TABLE is text with one "
                                   "NAME = EXPRESSION per line (H[1,1] = ..., B[2,3] = ..., G[1,2] = ..., "
                                   "A[3,1] = ..., d[2] = ...; other names are definitions, applied in order) or "
                                   "JSON with 'entries' and 'definitions'. Symbols: q1..qn, qd1..qdn, omega_x.., "
                                   "alpha_x.., accel_x...")
    c.add_argument("table", help="entry table file (.txt or .json)")
    c.add_argument("--source", required=True, help="robot, as for 'stridyn generate' (required)")
    c.add_argument("--tip", required=True, metavar="FRAME", help="frame at the end of the leg (required)")
    c.add_argument("--root", metavar="FRAME", help="root frame (default: the free-flyer body)")
    c.add_argument("--samples", type=int, default=20, metavar="N", help="random states (default: 20)")
    c.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    c.add_argument("--json", metavar="FILE", help="also write the records as JSON here (default: none)")
    c.set_defaults(func=run_check)


def run_generate(args) -> int:
    """Derive, compile, compare; print the summary."""
    import time

    from stridyn.errors import InputError
    from stridyn.symbolic import derive
    from stridyn.symbolic.check import random_states
    from stridyn.symbolic.reference import reference, relative_errors

    if args.samples < 1:
        raise InputError(f"--samples must be >= 1, got {args.samples}", args.samples)
    der = derive(args.source, args.tip, root=args.root, parameters=args.parameters)
    entries = der.structure()  # entry -> recursion value: zeros known without building closed forms
    nonzero = sum(1 for v in entries.values() if v != 0)
    t0 = time.perf_counter()
    f = der.compile()
    q, qd, base = random_states(der, args.samples, 0)
    out = f(q, qd, base)
    first = time.perf_counter() - t0
    errors = relative_errors(out, reference(der.chain, q, qd, base))
    print(f"{der.chain.description.name}: {der.chain.root} -> {der.chain.tip}, {der.n} joints "
          f"({', '.join(f'{j.name} ({j.kind})' for j in der.chain.joints)})")
    print(f"generation: {der.seconds:.2f} s ({args.parameters} parameters); compile or load + first call: {first:.2f} s")
    print(f"entries: {len(entries)} ({nonzero} non-zero) in H, B ({len(der.products)} velocity products), G, A, d")
    if der.parameters:
        print(f"parameters: {', '.join(str(s) for s in der.parameters)}")
    worst = max(errors, key=errors.get)
    print(f"max relative error vs Pinocchio over {args.samples} states (body moving and tilted): "
          f"{errors[worst]:.2e} ({worst})")
    if args.output:
        print(f"wrote {der.to_python(Path(args.output))}")
    if args.latex:
        Path(args.latex).write_text(der.to_latex())
        print(f"wrote {args.latex}")
    return 0


def run_check(args) -> int:
    """Check the table; 1 if any entry is wrong or missing."""
    import json

    from stridyn.errata import format_table, summary
    from stridyn.symbolic.check import check, read_table

    entries, definitions = read_table(args.table)
    records = check(entries, args.source, args.tip, root=args.root, definitions=definitions, samples=args.samples,
                    seed=args.seed)
    print(format_table(records))
    if args.json:
        Path(args.json).write_text(json.dumps({"summary": summary(records), "records": [r.to_dict() for r in records]},
                                              indent=2) + "\n")
        print(f"wrote {args.json}")
    return 1 if any(r.status != "ok" for r in records) else 0
