"""Our return at a published budget, read by the rule the published number was read with.

A published row (experiments/published/*.csv) says in its `protocol` how its number was taken
from each run. Two rules occur:

- window: "per run the mean of the evaluations in (budget - W, budget]" (RLlib's baselines, W =
  100000; the finer-time rows, W = 100000 x K). Ours is then the mean of our evaluations with
  time_step in that window: a trailing window lags a rising curve, so the evaluation at the
  budget would flatter us against such a row.
- point (every other protocol): the evaluation at the budget, interpolated linearly between the
  two evaluations around it when none falls on it (a run evaluated on another grid).

scripts/plot --published and experiments/evidence_tables.py both read our runs through
our_value(), so the two always agree.
"""
import re

# "(budget - 100000, budget]": W in env steps, a plain integer (ASCII or Unicode minus).
WINDOW = re.compile(r"\(\s*budget\s*[-\u2212]\s*([0-9]+)\s*,\s*budget\s*\]")
# Wording that means a window was used; a protocol with it but no parsable WINDOW is refused, so
# that a new source's window is never read silently as a point.
MENTIONS_WINDOW = re.compile(r"window|budget\s*[-\u2212\u2013]|mean of (the|its) evaluations",
                             re.IGNORECASE)


class ProtocolError(ValueError):
    """A protocol that mentions a window this module cannot read; the message is one line."""


def window_of(protocol):
    """W of a window protocol, None of a point one. Raises ProtocolError when the text mentions a
    window but not as "(budget - W, budget]" with one W (guessing would change our numbers)."""
    text = protocol or ""
    widths = {int(w) for w in WINDOW.findall(text)}
    if len(widths) > 1:
        raise ProtocolError(f"protocol names several windows {sorted(widths)}: '{text}'")
    if widths:
        width = widths.pop()
        if width <= 0:
            raise ProtocolError(f"protocol window (budget - {width}, budget] is empty: '{text}'")
        return float(width)
    if MENTIONS_WINDOW.search(text):
        raise ProtocolError("protocol mentions a window but not as '(budget - W, budget]' "
                            f"with W in env steps: '{text}'")
    return None


def describe(protocol, budget):
    """How our value at `budget` is read, for a table: "mean over (150000, 250000]" or
    "at 250000"."""
    width = window_of(protocol)
    if width is None:
        return f"at {budget:.0f}"
    return f"mean over ({budget - width:.0f}, {budget:.0f}]"


def point_value(points, budget):
    """The evaluation at `budget` (the mean if a file logs several there), else the linear
    interpolation between the last evaluation before it and the first after; None without
    both. `points` is sorted by step."""
    at = [v for s, v in points if s == budget]
    if at:
        return sum(at) / len(at)
    before = [p for p in points if p[0] < budget]
    after = [p for p in points if p[0] > budget]
    if not before or not after:
        return None
    (x0, y0), (x1, y1) = before[-1], after[0]
    return y0 + (y1 - y0) * (budget - x0) / (x1 - x0)


def window_value(points, budget, width):
    """The mean of the evaluations in (budget - width, budget]; None if none falls there."""
    inside = [v for s, v in points if budget - width < s <= budget]
    return sum(inside) / len(inside) if inside else None


def our_value(protocol, budget, evaluations):
    """One run's value at a published row's `budget`, read by the row's `protocol` rule.
    `evaluations` are (time_step, eval_return_mean) pairs in any order. None when the run
    stopped before the budget, or (window rule) has no evaluation in the window."""
    width = window_of(protocol)
    points = sorted(evaluations, key=lambda p: p[0])
    if not points or points[-1][0] < budget:
        return None
    if width is None:
        return point_value(points, budget)
    return window_value(points, budget, width)
