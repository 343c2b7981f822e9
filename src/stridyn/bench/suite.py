"""What a benchmark suite provides: cases, the ratios between them, targets and extra tables.

Each module of :mod:`stridyn.bench.suites` defines ``SUITE``, a :class:`Suite`. Building the cases is
cheap (no robot is loaded until a case's ``setup`` runs), so listing them costs nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from stridyn.bench.harness import Case, Ratio, Result, Target


@dataclass(frozen=True)
class Table:
    """An extra result table (e.g. solutions found per sensing case) derived from a run's results.

    Attributes:
        title: heading.
        columns: column names.
        rows: one list of cells per row (numbers or text).
        note: one line under the table.
    """

    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple, ...]
    note: str = ""

    def to_dict(self) -> dict:
        """The table as JSON-ready data."""
        return {"title": self.title, "columns": list(self.columns), "rows": [list(r) for r in self.rows],
                "note": self.note}


@dataclass(frozen=True)
class Suite:
    """A named group of cases.

    Attributes:
        name: the suite's name (first component of its cases' names).
        description: one line.
        cases: ``cases()`` -> every case of the suite (``Case.quick`` says which a quick run keeps).
        ratios: ``ratios()`` -> the ratios between its cases.
        targets: ``targets()`` -> the speed goals it judges.
        tables: ``tables(results)`` -> extra tables from the results (only cases that ran are present).
    """

    name: str
    description: str
    cases: Callable[[], list[Case]]
    ratios: Callable[[], list[Ratio]] = lambda: []
    targets: Callable[[], list[Target]] = lambda: []
    tables: Callable[[Mapping[str, Result]], list[Table]] = field(default=lambda results: [])
