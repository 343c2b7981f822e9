"""Forward displacement of STriDER, one stage per module, in the order a call goes through them.

:mod:`.sensing` (which joints are read, the §3.2 case) → the candidates, in closed or polynomial form
(:mod:`.analytic`) or by multi-start Newton (:mod:`.numeric`) → :mod:`.verify` (each candidate on the
Pinocchio tripod, or kinematically in a batch) → :mod:`.twins` and :mod:`.solution` (selection, the
result types) → :mod:`.sensitivity` (pose covariance); :mod:`.tracker` follows a pose across control
cycles. The loop-closure equations the stages share are in :mod:`.closure`, below them all;
:func:`forward_displacement` (:mod:`.displacement`) is the entry point.
"""

from stridyn.strider.forward.displacement import forward_displacement

__all__ = ["forward_displacement"]
