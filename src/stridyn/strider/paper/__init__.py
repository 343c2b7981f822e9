"""The paper's results checked: Table 6 reproduced (:mod:`.table6`), the errata of Tables 2-6 and
eqs 1-10 (:mod:`.errata`, :mod:`.checks`).

The printed numbers themselves are data of the model (:mod:`stridyn.strider.model.paper_data`).
"""
