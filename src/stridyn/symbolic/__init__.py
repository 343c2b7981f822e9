"""Closed-form equations of motion for any leg of a robot description.

``derive(source, tip)`` reads the chain from the body (root) to ``tip`` out of the description and
generates ``H q̈ + B·products + gravity = A F + d + τ`` by unrolling the recursive algorithms on symbols
(:mod:`.recursion`, :mod:`.derivation`; closed forms on request); ``.compile()`` turns it into a compiled
callable (a C extension by default, :mod:`.ckernel`; numba or numpy, :mod:`.compiled`), ``.to_python(path)``
into a standalone module (:mod:`.emit`); :func:`check` compares a hand-derived entry table with it and
returns errata records (:mod:`.table_check`). The modules are named for what they hold, not for the
functions exported here, so ``stridyn.symbolic.derive`` and ``stridyn.symbolic.check`` are the functions.
See ``docs/symbolic.md``.
"""

from stridyn.symbolic.base import BaseState
from stridyn.symbolic.chain import Chain, ChainJoint, load_chain
from stridyn.symbolic.compiled import CompiledEOM, Dynamics
from stridyn.symbolic.derivation import Derivation, derive, generated
from stridyn.symbolic.grouping import BaseParameters, base_parameters
from stridyn.symbolic.table_check import Samples, check

__all__ = ["BaseState", "Chain", "ChainJoint", "load_chain", "Derivation", "derive", "CompiledEOM", "Dynamics",
           "generated", "BaseParameters", "base_parameters", "Samples", "check"]
