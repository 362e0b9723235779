# SPDX-License-Identifier: BSD-3-Clause
"""Pieces shared by the plotting modes: the input error, saving a figure, reading helpers."""

from pathlib import Path

import matplotlib.pyplot as plt

from dmpfield_tools.errors import ToolError as PlotError  # tools/plot prints it and exits 2


def require_file(path: Path, what: str) -> None:
    """Raises PlotError unless `path` is an existing regular file; `what` names it ("CSV")."""
    if not path.exists():
        raise PlotError(f"{what} {path}: no such file")
    if not path.is_file():
        raise PlotError(f"{what} {path}: not a regular file")


def save_png(fig: plt.Figure, out: Path) -> None:
    """Writes `fig` to the PNG `out` (creating its folder when missing) and closes it."""
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=100, format="png")
    except OSError as error:
        raise PlotError(f"cannot write the PNG {out}: {error.strerror or error}") from error
    finally:
        plt.close(fig)
