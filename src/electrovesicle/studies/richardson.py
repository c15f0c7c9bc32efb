"""Richardson extrapolation to the sharp-interface limit: fit f(b) = f0 + c b^p and report f0 and p.

From three widths b1 > b2 > b3 with values f1, f2, f3 the ratio of differences

    R = (f1 - f2) / (f2 - f3) = (b1^p - b2^p) / (b2^p - b3^p)

fixes the order p. The right-hand side rises strictly with p > 0 (from ln(b1/b2) / ln(b2/b3) at p -> 0 to
infinity), for any ratios b1/b2 and b2/b3, so p is the one root of a 1-D equation, found by bracketed root
finding on its logarithm (stable for large p and for ratios close to 1); then f0 = f3 - (f2 - f3) / ((b2/b3)^p - 1).
From two widths the order is assumed. Pure functions of numbers: no runs, no files.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from scipy.optimize import brentq

__all__ = ["CONSTANT_RTOL", "ORDER_RANGE", "Extrapolation", "extrapolate", "observed_order"]

ORDER_RANGE = (0.3, 6.0)
"""Orders p accepted as convergence, open interval; outside it the extrapolated value is left blank."""
CONSTANT_RTOL = 1e-12
"""Differences below this fraction of the largest |f| count as zero (a value the width does not change)."""
SEARCH = (1e-4, 100.0)
"""Bracket of the order search; a root outside it is reported as below/above it."""


@dataclass(frozen=True)
class Extrapolation:
    """The b -> 0 limit of one quantity.

    Attributes:
        value: the extrapolated f0 (the quantity's unit); NaN when the extrapolation failed.
        order: the observed order p (or the assumed one, see ``assumed``); NaN when unknown.
        assumed: True when ``order`` was assumed (two widths), not observed.
        note: why the extrapolation failed or what it rests on; "" for a clean three-width fit.
        widths: the widths used, m, largest first.
    """

    value: float
    order: float
    assumed: bool
    note: str
    widths: tuple[float, ...]

    @property
    def ok(self) -> bool:
        """Whether an extrapolated value exists."""
        return math.isfinite(self.value)


def _log_expm1(a: float) -> float:
    """ln(e^a - 1) for a > 0 without overflow."""
    return a + math.log1p(-math.exp(-a)) if a > 30.0 else math.log(math.expm1(a))


def _log_ratio(p: float, s: float, t: float) -> float:
    """ln[(b1^p - b2^p) / (b2^p - b3^p)] with s = ln(b1/b2), t = ln(b2/b3)."""
    return p * t + _log_expm1(p * s) - _log_expm1(p * t)


def observed_order(widths: Sequence[float], values: Sequence[float]) -> float:
    """The order p of f = f0 + c b^p through three points.

    Args:
        widths: b1 > b2 > b3 > 0, m.
        values: f1, f2, f3, with (f1 - f2) and (f2 - f3) of one sign and nonzero (monotone in b).

    Returns:
        p; ``0.0`` when no p > 0 fits (the differences do not shrink fast enough), the lower end of
        :data:`SEARCH` for a root below it and ``inf`` for one above it.

    Raises:
        ValueError: widths not strictly decreasing and positive, or values not strictly monotone.
    """
    b1, b2, b3 = (float(b) for b in widths)
    f1, f2, f3 = (float(f) for f in values)
    if not b1 > b2 > b3 > 0:
        raise ValueError(f"widths must satisfy b1 > b2 > b3 > 0, got {b1:g}, {b2:g}, {b3:g}")
    d1, d2 = f1 - f2, f2 - f3
    if not d1 * d2 > 0:
        raise ValueError("values are not strictly monotone in b")
    s, t, target = math.log(b1 / b2), math.log(b2 / b3), math.log(d1 / d2)

    def residual(p: float) -> float:
        return _log_ratio(p, s, t) - target

    lo, hi = SEARCH
    if residual(lo) >= 0.0:
        return 0.0 if target <= math.log(s / t) else lo
    if residual(hi) <= 0.0:
        return math.inf
    return float(brentq(residual, lo, hi, xtol=1e-14, rtol=1e-12, maxiter=200))


def _fmt(values: Sequence[float]) -> str:
    return ", ".join(f"{v:.6g}" for v in values)


def extrapolate(
    widths: Sequence[float],
    values: Sequence[float | None],
    order: float = 2.0,
    order_range: tuple[float, float] = ORDER_RANGE,
) -> Extrapolation:
    """The b -> 0 value of a quantity from its values at several interface widths.

    Widths without a finite value (a failed run) are left out; of the rest, the three smallest give f0 and the
    observed order p. With two widths, ``order`` is assumed.

    Args:
        widths: interface widths b, m, any order, distinct and positive.
        values: the quantity at each width (None or NaN: missing).
        order: the order assumed with two widths.
        order_range: the open interval of orders accepted as convergence.

    Returns:
        The :class:`Extrapolation`; a failed one (non-monotone values, an order outside ``order_range``, fewer
        than two values) has ``value`` NaN and says why in ``note``.
    """
    pairs = sorted(
        ((float(b), float(f)) for b, f in zip(widths, values, strict=True) if f is not None and math.isfinite(f)),
        reverse=True,
    )[-3:]
    used = tuple(b for b, _ in pairs)
    nan = math.nan
    if len(pairs) < 2:
        return Extrapolation(nan, nan, False, "needs values at two widths at least", used)
    bs, fs = [b for b, _ in pairs], [f for _, f in pairs]
    scale = max(abs(f) for f in fs)
    diffs = [fs[i] - fs[i + 1] for i in range(len(fs) - 1)]
    if all(abs(d) <= CONSTANT_RTOL * scale for d in diffs):
        return Extrapolation(fs[-1], nan, False, "the same at every width: no order", used)
    lo, hi = order_range
    if len(pairs) == 2:
        f0 = fs[1] - diffs[0] / math.expm1(order * math.log(bs[0] / bs[1]))
        return Extrapolation(f0, order, True, f"two widths: order {order:g} assumed", used)
    if not diffs[0] * diffs[1] > 0:
        return Extrapolation(nan, nan, False, f"not monotone in b ({_fmt(fs)})", used)
    p = observed_order(bs, fs)
    if not lo < p < hi:
        if p == 0.0:
            return Extrapolation(nan, nan, False, "no order p > 0 fits: the differences do not shrink", used)
        return Extrapolation(nan, p, False, f"observed order {p:.3g} outside ({lo:g}, {hi:g})", used)
    f0 = fs[2] - diffs[1] / math.expm1(p * math.log(bs[1] / bs[2]))
    return Extrapolation(f0, p, False, "", used)
