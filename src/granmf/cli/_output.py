"""Writing a command's result on stdout in the ``--format`` the user asked for."""

from __future__ import annotations

import csv
import json
import math
import sys


def emit(fmt: str, *, data, text, header=(), rows=(), indent: int = 2) -> None:
    """Print ``data`` as JSON, ``header`` + ``rows`` as CSV, or ``text()`` (a callable that
    returns the human-readable table) for ``fmt`` = ``"json"``, ``"csv"`` or ``"text"``."""
    if fmt == "json":
        json.dump(_strict(data), sys.stdout, indent=indent, allow_nan=False)
        sys.stdout.write("\n")
    elif fmt == "csv":
        writer = csv.writer(sys.stdout, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)
    else:
        sys.stdout.write(text() + "\n")


def _strict(value):
    """``value`` with the non-finite floats (``mu = inf``, an undefined ratio) as the strings
    ``"inf"``, ``"-inf"``, ``"nan"``: strict JSON has no Infinity or NaN (Python's
    ``float("inf")`` reads the strings back)."""
    if isinstance(value, dict):
        return {k: _strict(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_strict(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    return value
