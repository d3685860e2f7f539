"""Writing a command's result on stdout in the ``--format`` the user asked for."""

from __future__ import annotations

import csv
import json
import sys


def emit(fmt: str, *, data, text, header=(), rows=(), indent: int = 2) -> None:
    """Print ``data`` as JSON, ``header`` + ``rows`` as CSV, or ``text()`` (a callable that
    returns the human-readable table) for ``fmt`` = ``"json"``, ``"csv"`` or ``"text"``."""
    if fmt == "json":
        json.dump(data, sys.stdout, indent=indent)  # mu = inf is written as Infinity
        sys.stdout.write("\n")
    elif fmt == "csv":
        writer = csv.writer(sys.stdout, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)
    else:
        sys.stdout.write(text() + "\n")
