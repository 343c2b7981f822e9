"""Which Xacro argument each generated parameter is, found by expanding the Xacro with probe values.

A symbolic derivation names its parameters after the chain (``px2``, ``m3``, ``Izz4``, see
:func:`stridyn.symbolic.derivation.parameter_table`); a hand derivation names them after the design
(``L1``, ``m3``, ``I4_33``). Expanding the Xacro once with every numeric argument set to a distinct
probe value and reading the chain's numbers back tells, for each generated parameter, the argument
it equals (up to sign) — no parsing of macros, the Xacro processor does the work.
"""

from __future__ import annotations

from pathlib import Path

from stridyn import descriptions
from stridyn.errors import DescriptionError
from stridyn.symbolic.chain import load_chain


def _numeric(text: str | None) -> bool:
    try:
        float(text)
    except (TypeError, ValueError):
        return False
    return True


def xacro_parameters(source: str | Path, tip: str, *, root: str | None = None) -> dict[str, tuple[str, int]]:
    """Map each non-zero parameter of the chain to the Xacro argument it equals.

    Args:
        source: bundled robot name or Xacro path (its ``<xacro:arg>`` with numeric defaults are probed).
        tip, root: the chain, as :func:`stridyn.symbolic.derive`.

    Returns:
        generated parameter name -> (argument name, sign ±1); parameters that are no argument (zeros,
        numbers written in the Xacro) are absent.

    Raises:
        DescriptionError: the source has no numeric Xacro arguments or does not expand with the probes.
    """
    from stridyn.symbolic.derivation import parameter_table

    args = [a for a, default in descriptions.xacro_arguments(source).items() if _numeric(default)]
    if not args:
        raise DescriptionError(f"{source!r} declares no numeric xacro arguments to map parameters to", source)
    # distinct, positive, close to 1: valid lengths and masses, and inertias that meet the triangle inequality
    probe = {a: 1.0 + 0.0137 * (k + 1) for k, a in enumerate(args)}
    table = parameter_table(load_chain(descriptions.load(source, probe), tip, root=root))
    out = {}
    for name, (value, _) in table.items():
        for a, v in probe.items():
            if abs(abs(value) - v) <= 1e-9 * v:
                out[name] = (a, 1 if value > 0 else -1)
                break
    return out
