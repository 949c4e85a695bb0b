"""Argument types of the command line: numbers checked at parse time, in one line."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import TypeVar

N = TypeVar("N", int, float)


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive(text: str) -> float:
    """A number > 0."""
    value = _number(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return value


def non_negative(text: str) -> float:
    """A number >= 0."""
    value = _number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return value


def seed(text: str) -> int:
    """A random seed in [0, 2^31)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer seed, got {text!r}") from None
    if not 0 <= value < 2**31:
        raise argparse.ArgumentTypeError(f"seed must be in [0, 2^31), got {text!r}")
    return value


def positive_int(text: str) -> int:
    """An integer > 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected an integer > 0, got {text!r}")
    return value


def between(low: float, high: float, unit: str = "") -> Callable[[str], float]:
    """A number in [low, high]: the range a command can work with, so that no option can
    make it allocate without bound (a pole every micrometre, a film at 10^9 frames/s)."""
    return _ranged(_number, "a number", f"{low:g} to {high:g}" + (f" {unit}" if unit else ""),
                   low, high)


def int_between(low: int, high: int) -> Callable[[str], int]:
    """An integer in [low, high]."""
    return _ranged(_integer, "an integer", f"{low} to {high}", low, high)


def window_size(text: str) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` in pixels, each from 200 to 8000 (``1280x900``)."""
    parts = text.lower().split("x")
    try:
        width, height = (int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT in pixels (1280x900), got {text!r}") from None
    if not (200 <= width <= 8000 and 200 <= height <= 8000):
        raise argparse.ArgumentTypeError(
            f"expected a width and a height from 200 to 8000 pixels, got {text!r}")
    return width, height


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None


def _ranged(read: Callable[[str], N], kind: str, span: str, low: float, high: float
            ) -> Callable[[str], N]:
    """`read`, refusing a value outside [low, high] ("expected KIND from SPAN")."""

    def parse(text: str) -> N:
        value = read(text)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected {kind} from {span}, got {text!r}")
        return value

    parse.__name__ = kind.split()[-1]
    return parse
