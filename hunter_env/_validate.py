"""Argument checks with errors a user can act on: which argument, what was wrong, what is
allowed. Each check returns the value in its plain Python type.

``where`` names the owner of the argument as the message should start, e.g.
``"HunterEnv argument"`` -> "HunterEnv argument width must be an integer >= 1, got 0".
"""

from __future__ import annotations

import functools
import inspect
import math
from collections.abc import Callable
from typing import Any

import numpy as np

_NUMBER = (int, float, np.integer, np.floating)
#: ``where`` for the env's constructor arguments
ENV_ARGUMENT = "HunterEnv argument"


def _prefix(where: str, name: str) -> str:
    return f"{where} {name}" if where else name


def _finite(value: Any) -> bool:
    """A finite number as a float (an int beyond the float range, e.g. 10**400, is not)."""
    try:
        return math.isfinite(float(value))
    except OverflowError:
        return False


def _shown(value: Any) -> str:
    """``repr(value)``, an integer too large for a float as its magnitude (its repr may be
    thousands of digits, or refused by Python)."""
    if isinstance(value, int) and abs(value).bit_length() > 1024:
        return f"an integer of about 10**{int(abs(value).bit_length() * math.log10(2))}"
    return repr(value)


def number(
    where: str,
    name: str,
    value: Any,
    minimum: float = 0.0,
    strict: bool = False,
    what: str = "number",
    maximum: float = math.inf,
    unit: str = "",
) -> float:
    """A finite real number (not a bool) >= ``minimum`` (> with ``strict``) and <= ``maximum``,
    as a float. With a finite ``maximum`` the message gives the interval, ``unit`` after it."""
    ok = isinstance(value, _NUMBER) and not isinstance(value, (bool, np.bool_))
    if ok and _finite(value) and (value > minimum if strict else value >= minimum):
        if value <= maximum:
            return float(value)
    if math.isfinite(maximum):
        low = "(" if strict else "["
        allowed = f"in {low}{minimum:g}, {maximum:g}]{unit}"
    else:
        allowed = f"{'>' if strict else '>='} {minimum:g}{unit}"
    raise ValueError(
        f"{_prefix(where, name)} must be a finite {what} {allowed}, got {_shown(value)}"
    )


def integer(where: str, name: str, value: Any, minimum: int = 1) -> int:
    """An integer (not a bool) >= ``minimum``, as an int."""
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= minimum:
        return int(value)
    raise ValueError(f"{_prefix(where, name)} must be an integer >= {minimum}, got {value!r}")


def boolean(where: str, name: str, value: Any) -> bool:
    """True or False (numpy's too), as a bool."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{_prefix(where, name)} must be True or False, got {value!r}")
    return bool(value)


def positive_range(where: str, name: str, value: Any) -> tuple[float, float] | None:
    """None (off) or a pair (low, high) with 0 < low <= high, as floats."""
    if value is None:
        return None
    try:
        low, high = value
    except (TypeError, ValueError):
        raise ValueError(
            f"{_prefix(where, name)} must be None or a pair (low, high), got {value!r}"
        ) from None
    low = number(where, f"{name}[0]", low, 0.0, strict=True)
    high = number(where, f"{name}[1]", high, 0.0, strict=True)
    if low > high:
        raise ValueError(f"{_prefix(where, name)}: low {low:g} is above high {high:g}")
    return low, high


def construct(where: str, name: str, factory: Callable[..., Any], **kwargs: Any) -> Any:
    """``factory(**kwargs)``, its TypeError or ValueError re-raised as a ValueError that says
    which argument it came from."""
    try:
        return factory(**kwargs)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{_prefix(where, name)}: {err}") from err


def known_keywords(init: Callable[..., None]) -> Callable[..., None]:
    """Decorate an ``__init__``: an unknown keyword argument raises ValueError naming it and the
    allowed ones (a TypeError otherwise), while the signature stays ``init``'s own for
    introspection (``inspect.signature`` follows ``__wrapped__``)."""
    allowed = sorted(p for p in inspect.signature(init).parameters if p != "self")
    owner = init.__qualname__.rpartition(".")[0] or init.__qualname__

    @functools.wraps(init)
    def checked(self: Any, *args: Any, **kwargs: Any) -> None:
        unknown = sorted(set(kwargs) - set(allowed))
        if unknown:
            raise ValueError(f"{owner}: unknown argument(s) {unknown}; the arguments are {allowed}")
        init(self, *args, **kwargs)

    return checked
