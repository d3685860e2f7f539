"""Helpers shared by the test files."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"


def run_notebook(name: str, *, timeout: int = 600):
    """Execute ``notebooks/<name>`` in fast mode (``GRANMF_FAST=1``) and return it.

    The notebook runs in a fresh kernel with the notebooks folder as working directory;
    any cell error fails the test with the cell's traceback.
    """
    import nbformat
    from nbclient import NotebookClient

    path = NOTEBOOKS / name
    nb = nbformat.read(path, as_version=4)
    old = os.environ.get("GRANMF_FAST")
    os.environ["GRANMF_FAST"] = "1"
    try:
        resources = {"metadata": {"path": str(NOTEBOOKS)}}
        client = NotebookClient(nb, timeout=timeout, kernel_name="python3", resources=resources)
        client.execute()
    finally:
        if old is None:
            os.environ.pop("GRANMF_FAST", None)
        else:
            os.environ["GRANMF_FAST"] = old
    return nb


def assert_statistically_close(estimate, expected, stderr, *, n_sigma: float = 5.0, floor=0.0):
    """Assert ``|estimate - expected| <= n_sigma * stderr + floor`` elementwise.

    ``stderr`` is the standard error of ``estimate``; ``floor`` an absolute allowance for a
    deterministic error (quadrature, discretisation) that must be justified at the call site.
    """
    estimate, expected, stderr = np.broadcast_arrays(
        np.asarray(estimate, float), np.asarray(expected, float), np.asarray(stderr, float)
    )
    dev = np.abs(estimate - expected)
    bound = n_sigma * stderr + floor
    assert np.all(dev <= bound), (
        f"deviation {dev} exceeds {n_sigma} standard errors {stderr} (+ floor {floor}): "
        f"estimate {estimate}, expected {expected}"
    )


def notebook_outputs(nb) -> tuple[str, int]:
    """The printed text of an executed notebook's code cells and its number of PNG figures."""
    text, images = [], 0
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        for out in cell.get("outputs", []):
            text.append(out.get("text", ""))
            data = out.get("data", {})
            text.append(data.get("text/plain", "") if "image/png" not in data else "")
            images += "image/png" in data
    return "".join(text), images
