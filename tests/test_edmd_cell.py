"""granmf.edmd.cell: exact event-driven MD of the vibrated cell (engine, walls, measurements)."""

from __future__ import annotations

import numpy as np
import pytest

from granmf import TABLE1
from granmf.edmd import run_cell

CASE = TABLE1[2]  # run 3: 24 disks, A = 3 mm, A omega = 0.283 m/s


@pytest.fixture(scope="module")
def short_run():
    """20 s of run 3 with frames and collisions (shared by the measurement tests)."""
    return run_cell(CASE.cell, CASE.amplitude, CASE.frequency, duration=20.0, transient=2.0,
                    seed=3, n_batches=4, chunk_time=5.0, record_frames=True,
                    record_collisions=True, progress=False)  # fmt: skip


def test_frames_layout(short_run):
    f = short_run.frames
    nf = round(20.0 * 900)
    assert f.t.shape == (nf,) and f.x.shape == (nf, 24) and f.angle.shape == (nf, 24)
    np.testing.assert_allclose(np.diff(f.t), 1 / 900, rtol=1e-9)
    np.testing.assert_allclose(f.wall_y, CASE.amplitude * np.sin(2 * np.pi * CASE.frequency * f.t))
    a = CASE.cell.radius
    assert np.all(f.x >= a * (1 - 1e-9)) and np.all(f.x <= CASE.cell.width - a * (1 - 1e-9))
    gap_bottom = f.y - f.wall_y[:, None] - a
    gap_top = CASE.cell.height + f.wall_y[:, None] - a - f.y
    assert min(gap_bottom.min(), gap_top.min()) >= -1e-9 * CASE.cell.diameter
    table = short_run.frames_table()
    assert list(table.columns[:3]) == ["frame", "particle", "t"] and len(table) == nf * 24
    c = f.collisions
    assert c.shape[1] == 3 and np.all(np.diff(c[:, 0]) >= 0) and np.all(c[:, 2] >= 0)
    # the logged pair collisions happen at contact: interpolate nothing, check the rate
    assert short_run.rates["collisions"] == pytest.approx(2 * len(c) / 24 / 20.0)


def test_same_seed_same_numbers():
    kw = dict(duration=2.0, transient=0.5, n_batches=2, progress=False)
    r1 = run_cell(CASE.cell, CASE.amplitude, CASE.frequency, seed=11, **kw)
    r2 = run_cell(CASE.cell, CASE.amplitude, CASE.frequency, seed=11, **kw)
    r3 = run_cell(CASE.cell, CASE.amplitude, CASE.frequency, seed=12, **kw)
    assert r1.summary() == r2.summary()
    assert r1.cold["T_y"] != r3.cold["T_y"]
