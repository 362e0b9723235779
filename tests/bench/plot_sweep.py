#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Draws `dmp-bench --sweep` as a PNG: step and fit cost against N, dimensions and samples.

    build/bin/dmp-bench --sweep | tail -n 1 > sweep.json
    .venv/bin/python tests/bench/plot_sweep.py sweep.json --out docs/sweep.png

Reads the JSON object of the sweep's last line (per curve, rows [x, step_us, fit_ms, learn_ms,
dense_fit_ms]; null where not measured) and draws one column per curve: the step (us) above,
the fit (banded, ms), the whole learning (ms) and the dense fit it replaced (ms) below, on
log-log axes. A curve "obstacles" (the tick, rows [count, tick_us]) is drawn when present.
Exit codes: 0 done, 2 bad input.
"""

import argparse
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LABELS = {
    "N": "basis functions N (D 7, 10 001 samples)",
    "dimensions": "dimensions D (N 100, 10 001 samples)",
    "samples": "samples T (N 100, D 7)",
    "obstacles": "obstacles (whole-arm tick)",
}


def column(rows: list[list], i: int) -> tuple[list, list]:
    return [r[0] for r in rows if r[i] is not None], [r[i] for r in rows if r[i] is not None]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sweep", help="file with dmp-bench --sweep's last line (JSON)")
    parser.add_argument("--out", default="sweep.png", help="PNG to write (default sweep.png)")
    args = parser.parse_args()
    try:
        with open(args.sweep) as f:
            data = json.loads(f.read().strip().splitlines()[-1])
    except (OSError, ValueError, IndexError) as error:
        print(
            f"plot_sweep: {args.sweep}: {error} (expected dmp-bench --sweep's JSON line)",
            file=sys.stderr,
        )
        return 2
    curves = [name for name in ("N", "dimensions", "samples", "obstacles") if name in data]
    if not curves:
        print(f"plot_sweep: {args.sweep}: no curve N, dimensions, samples", file=sys.stderr)
        return 2
    figure, axes = plt.subplots(2, len(curves), figsize=(4.2 * len(curves), 7), squeeze=False)
    for c, name in enumerate(curves):
        rows = data[name]
        top, bottom = axes[0][c], axes[1][c]
        if name == "obstacles":
            top.plot(*column(rows, 1), "o-", label="tick")
            top.set_ylabel("tick (us)")
            bottom.axis("off")
        else:
            top.plot(*column(rows, 1), "o-", label="step")
            top.set_ylabel("step (us)")
            bottom.plot(*column(rows, 2), "o-", label="fit, banded")
            bottom.plot(*column(rows, 3), "s--", label="learning (fit + targets)")
            bottom.plot(*column(rows, 4), "x:", label="fit, dense LDL^T (before)")
            bottom.set_ylabel("ms")
            bottom.set_xscale("log")
            bottom.set_yscale("log")
            bottom.set_xlabel(LABELS[name])
            bottom.grid(True, which="both", alpha=0.3)
            bottom.legend(fontsize=8)
        top.set_xscale("log")
        top.set_yscale("log")
        top.set_title(LABELS[name], fontsize=9)
        top.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    figure.savefig(args.out, dpi=110)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
