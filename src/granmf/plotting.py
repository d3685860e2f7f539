"""Matplotlib figures of granmf results (Figs. 8-11 of the paper and the model comparisons).

matplotlib is imported inside the functions, so importing this module is cheap; figures are
written atomically with :func:`save_figure` (non-interactive Agg backend).
"""

from __future__ import annotations

import os
import tempfile


def new_figure(nrows: int = 1, ncols: int = 1, **kwargs):
    """``(fig, axes)`` from a non-interactive Agg figure (no display needed)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=kwargs.pop("figsize", (5.0 * ncols, 3.8 * nrows)), layout="constrained")
    axes = fig.subplots(nrows, ncols, **kwargs)
    return fig, axes


def save_figure(fig, path, *, dpi: int = 120) -> str:
    """Write ``fig`` to ``path`` atomically (temporary file + rename); the format follows the
    suffix (``.png``, ``.pdf``, ``.svg``).  Returns the path."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    suffix = os.path.splitext(path)[1] or ".png"
    fd, tmp = tempfile.mkstemp(dir=directory, suffix=suffix)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=dpi, format=suffix.lstrip("."))
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path
