"""Checks for settings dataclasses: each error names the field, its value and the allowed range."""

from __future__ import annotations

import math
from typing import Any, Iterable


class SettingsError(ValueError):
    """A diagnostics setting has a wrong type or lies outside its allowed range."""


def check_number(owner: str, name: str, value: Any, low: float, high: float, *,
                 integer: bool = False, low_open: bool = False, optional: bool = False) -> None:
    """Raise SettingsError unless `value` is a number in the range (None allowed if optional).

    Args:
        owner: dataclass name, e.g. "DiagnosticsSettings".
        name: field name.
        value: the value to check.
        low, high: inclusive bounds (`low_open`: low itself excluded).
        integer: the value must be an int (bool is not).
        optional: None is accepted.
    """
    where = f"{owner}.{name}"
    if value is None and optional:
        return
    kind = "an integer" if integer else "a number"
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            (integer and not isinstance(value, int)):
        raise SettingsError(f"{where} = {value!r} is not {kind}" + (" or None" if optional else ""))
    if not math.isfinite(value):
        raise SettingsError(f"{where} = {value!r} is not finite (allowed range "
                            f"{'(' if low_open else '['}{low:g}, {high:g}])")
    if value < low or value > high or (low_open and value == low):
        raise SettingsError(f"{where} = {value:g} is outside the allowed range "
                            f"{'(' if low_open else '['}{low:g}, {high:g}]")


def check_choice(owner: str, name: str, value: Any, allowed: Iterable[str]) -> None:
    """Raise SettingsError unless `value` is one of `allowed`."""
    allowed = tuple(allowed)
    if value not in allowed:
        raise SettingsError(f"{owner}.{name} = {value!r} is not one of {', '.join(allowed)}")


def check_order(owner: str, low_name: str, low: float, high_name: str, high: float) -> None:
    """Raise SettingsError unless low < high."""
    if not low < high:
        raise SettingsError(f"{owner}.{low_name} = {low:g} must be below "
                            f"{owner}.{high_name} = {high:g}")
