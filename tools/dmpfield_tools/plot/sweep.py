# SPDX-License-Identifier: BSD-3-Clause
"""`tools/plot sweep`: dmp-bench --sweep's curves as a PNG (issue #22's scaling curves).

The sweep's last line is one JSON object: per DMP curve ("N", "dimensions", "samples") rows
[x, step_us, fit_ms, learn_ms, dense_fit_ms, dense_step_us] (null where not measured), and
"obstacles": rows [count, tick_us, reference_tick_us]. One column per curve: the step and the step
it replaced (all N activations) above, the banded fit, the whole learning and the dense fit it
replaced below, on log-log axes; the whole-arm tick and the same on the arm avoidance's reference
path (the code before its broad phase and fast path) against the obstacles.
"""

import json
from pathlib import Path

import matplotlib.pyplot as plt

from dmpfield_tools.plot.common import PlotError, require_file, save_png

LABELS = {
    "N": "basis functions N (D 7, 10 001 samples)",
    "dimensions": "dimensions D (N 100, 10 001 samples)",
    "samples": "samples T (N 100, D 7)",
    "obstacles": "obstacles 5 cm from the links (whole-arm tick)",
}
COLUMNS = {"N": 6, "dimensions": 6, "samples": 6, "obstacles": 3}


def read_sweep(path: Path) -> dict:
    """The JSON object of `path`'s last line, its curves checked; PlotError names what is wrong."""
    require_file(path, "sweep")
    try:
        lines = path.read_text(encoding="utf-8").strip().splitlines()
        data = json.loads(lines[-1]) if lines else None
    except (OSError, UnicodeDecodeError, ValueError) as error:
        raise PlotError(
            f"sweep {path}: {error} (expected dmp-bench --sweep's JSON line)"
        ) from error
    if not isinstance(data, dict) or not any(name in data for name in COLUMNS):
        raise PlotError(
            f"sweep {path}: no curve N, dimensions, samples or obstacles in its last line"
        )
    for name, width in COLUMNS.items():
        rows = data.get(name, [])
        for i, row in enumerate(rows):
            if not isinstance(row, list) or len(row) != width:
                raise PlotError(f"sweep {path}: {name}[{i}] = {row!r}: expected a row of {width}")
            if not all(v is None or isinstance(v, (int, float)) for v in row):
                raise PlotError(f"sweep {path}: {name}[{i}] = {row!r}: expected numbers or null")
    return data


def _column(rows: list[list], i: int) -> tuple[list, list]:
    kept = [r for r in rows if r[i] is not None and r[0] is not None]
    return [r[0] for r in kept], [r[i] for r in kept]


def sweep_figure(data: dict) -> plt.Figure:
    """The figure of a sweep read by read_sweep."""
    curves = [name for name in COLUMNS if data.get(name)]
    fig, axes = plt.subplots(2, len(curves), figsize=(4.2 * len(curves), 7), squeeze=False)
    for c, name in enumerate(curves):
        rows = data[name]
        top, bottom = axes[0][c], axes[1][c]
        top.set_title(LABELS[name], fontsize=9)
        top.set_yscale("log")
        top.grid(True, which="both", alpha=0.3)
        if name == "obstacles":
            top.plot(*_column(rows, 1), "o-", label="tick")
            top.plot(*_column(rows, 2), "x:", label="reference path (before)")
            top.set_ylabel("whole-arm tick (us)")
            top.set_xlabel("obstacles")
            top.legend(fontsize=8)
            bottom.axis("off")
            continue
        top.plot(*_column(rows, 1), "o-", label="step")
        top.plot(*_column(rows, 5), "x:", label="step, all N activations (before)")
        top.set_ylabel("step (us)")
        top.set_xscale("log")
        top.legend(fontsize=8)
        bottom.plot(*_column(rows, 2), "o-", label="fit, banded")
        bottom.plot(*_column(rows, 3), "s--", label="learning (fit + targets)")
        bottom.plot(*_column(rows, 4), "x:", label="fit, dense LDL^T (before)")
        bottom.set_ylabel("ms")
        bottom.set_xscale("log")
        bottom.set_yscale("log")
        bottom.set_xlabel(LABELS[name])
        bottom.grid(True, which="both", alpha=0.3)
        bottom.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_sweep(path: Path, out: Path) -> str:
    """Draws the sweep in `path` into the PNG `out`; returns a one-line summary."""
    data = read_sweep(path)
    save_png(sweep_figure(data), out)
    counts = ", ".join(f"{name} {len(data[name])}" for name in COLUMNS if data.get(name))
    return f"curves: {counts} points"
