"""“Where feeler falls short, and why”: every report row with a target, compared by one rule.

The report code turns each row of its tables that carries a paper's, a peer's or a goal's figure
into a :class:`Target` — read from the same results the table prints — and
:func:`add_shortfalls_section` lists those that miss. **The rule**, the same for every row:

    a row misses when its measured value is worse than the target by more than its margin,

* *worse* per metric (:attr:`Target.better`): lower for an accuracy, a success rate or a share
  of runs (``"higher"`` is better); higher for an error (``"lower"``); farther either way for a
  figure the reproduction should match (``"closer"``: Table I over all surfaces, where a
  synthetic set easier than the paper's is a miss of the reproduction too);
* the *margin* is the recorded spread of the measured value (the standard deviation over the
  repeated splits, where the report has one) or, where it has none, the precision the figures
  are compared at (:attr:`Target.floor`: 1 point for percentages, 0.1 mm for distances, none
  for a goal), whichever is larger;
* a target that must be *beaten* (:attr:`Target.strict`, "below dead reckoning") misses on a
  tie too.

The targets of each report: :func:`feeler.reproduce.targets_rod.giguere2009_targets`,
:func:`feeler.reproduce.targets_whisker.crunchbot2011_targets` and
:func:`~feeler.reproduce.targets_whisker.localization_targets`; each target carries the cause
the section prints if it misses (read from the same results where they show it).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from feeler._validation import check_choice
from feeler.reproduce.report import Report

__all__ = ["BETTER", "Shortfall", "Target", "add_shortfalls_section", "shortfalls"]

#: Which way a metric is better.
BETTER = ("higher", "lower", "closer")


@dataclass(frozen=True)
class Target:
    """One report row's measured value beside the figure it is compared with.

    Attributes
    ----------
    table : str
        The report table (its heading) the row is in.
    row : tuple of str
        The leading cells that name the row in that table.
    what : str
        The row as the shortfall section names it.
    target, measured : float
        The paper's, peer's or goal's figure and feeler's, in the same unit.
    better : {"higher", "lower", "closer"}
    spread : float
        Recorded spread of ``measured`` (standard deviation over splits), 0 if none.
    floor : float
        The smallest margin (the precision the figures are compared at).
    strict : bool
        The target must be beaten: a tie misses.
    source : str
        Whose figure: ``"paper"``, ``"Lepora et al. 2010"``, ``"goal"``, ...
    target_text, measured_text : str
        How the section prints them.
    why : str
        The cause, printed if the row misses.
    """

    table: str
    row: tuple[str, ...]
    what: str
    target: float
    measured: float
    better: str
    target_text: str
    measured_text: str
    why: str
    spread: float = 0.0
    floor: float = 0.0
    strict: bool = False
    source: str = "paper"

    def __post_init__(self) -> None:
        check_choice("better", self.better, BETTER)

    @property
    def margin(self) -> float:
        """``max(spread, floor)``."""
        return max(self.spread, self.floor)

    @property
    def deficit(self) -> float:
        """How much worse than the target the measured value is (negative: better)."""
        d = self.measured - self.target
        return {"higher": -d, "lower": d, "closer": abs(d)}[self.better]

    @property
    def missed(self) -> bool:
        """The rule of the module text (False for a value that is not a number)."""
        if not (math.isfinite(self.measured) and math.isfinite(self.target)):
            return False
        return self.deficit > self.margin or (self.strict and self.deficit >= self.margin)


@dataclass(frozen=True)
class Shortfall:
    """One figure that misses its target, as the section prints it."""

    what: str
    paper: str
    feeler: str
    why: str


def shortfalls(targets: Iterable[Target]) -> list[Shortfall]:
    """The targets that miss (:attr:`Target.missed`), in order, as section rows."""
    return [Shortfall(t.what, t.target_text, t.measured_text, t.why)
            for t in targets if t.missed]


def add_shortfalls_section(report: Report, targets: Sequence[Target]) -> None:
    """The section "Where feeler falls short, and why": the rule, then every missed row."""
    targets = list(targets)
    rows = shortfalls(targets)
    report.heading("Where feeler falls short, and why")
    rule = (
        f"All {len(targets)} rows of this report that carry a paper's, a peer's or a goal's "
        "figure are compared by one rule: a row misses when feeler's value is worse than the "
        "target by more than its margin — worse meaning lower for an accuracy or a share of "
        "runs, higher for an error, farther either way for a figure to match (Table I, all "
        "surfaces); the margin is the recorded spread over the repeated splits where there is "
        "one, else the figures' precision (1 point, 0.1 mm; none for a goal); a target to beat "
        "(dead reckoning) misses on a tie. Numbers come from this report's own runs (see "
        "`results.json`)."
    )
    if not rows:
        report.paragraph(rule + " None misses.")
        return
    report.paragraph(rule + f" {len(rows)} miss:")
    report.table(["figure", "target", "feeler", "why"],
                 [[r.what, r.paper, r.feeler, r.why] for r in rows])
