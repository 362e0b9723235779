# SPDX-License-Identifier: BSD-3-Clause
"""Reading the CSV that dmp-rollout writes (config/README.md "What dmp-rollout writes") for
`tools/plot rollout`. Columns: t; y1..yD (v1..vD are not read); qw qx qy qz (wx wy wz are not
read); demo_y1..demo_yD, demo_qw..demo_qz; o<i>_x1..o<i>_xD for each moving obstacle i.
"""

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dmpfield_tools.plot.common import PlotError, require_file

QUATERNION = ("qw", "qx", "qy", "qz")  # the orientation columns, scalar first
_MOVING_COLUMN = re.compile(r"^o(\d+)_x(\d+)$")


@dataclass
class RolloutCsv:
    """The columns of a dmp-rollout CSV; n rows, D position dimensions."""

    path: Path
    t: np.ndarray  # (n,) s
    y: np.ndarray | None  # (n, D), None without a position part
    demo_y: np.ndarray | None  # (n, D), the demonstration at the same phase
    q: np.ndarray | None  # (n, 4) [w, x, y, z], None without an orientation part
    demo_q: np.ndarray | None  # (n, 4)
    moving: dict[int, np.ndarray]  # obstacle number (1-based, as in the config) -> (n, D) centre


def read_rollout_csv(path: Path) -> RolloutCsv:
    """Reads and checks the CSV `path`; raises PlotError naming the file, line and column."""
    require_file(path, "CSV")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise PlotError(f"CSV {path}: cannot read it: {error}") from error
    header: list[str] | None = None
    rows: list[list[float]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        fields = [field.strip() for field in line.split(",")]
        if header is None:
            header = fields
            continue
        rows.append(_parse_row(path, number, header, fields))
    if header is None:
        raise PlotError(f"CSV {path}: empty (expected dmp-rollout's header row t, y1, ...)")
    columns = _column_index(path, header)
    if len(rows) < 2:
        raise PlotError(f"CSV {path}: {len(rows)} data row(s): expected at least 2")
    data = np.array(rows)
    t = data[:, columns["t"]]
    if np.any(np.diff(t) <= 0.0):
        row = int(np.argmax(np.diff(t) <= 0.0)) + 1
        raise PlotError(
            f"CSV {path}: t = {t[row]:g} in data row {row + 1}: expected increasing times"
        )

    y_columns = _numbered(path, columns, "y")
    dimensions = len(y_columns)
    demo_y_columns = _numbered(path, columns, "demo_y")
    if demo_y_columns and len(demo_y_columns) != dimensions:
        raise PlotError(
            f"CSV {path}: {len(demo_y_columns)} demo_y columns: expected {dimensions} (as y1..yD)"
        )
    q_columns = _quaternion(path, columns, "")
    if not y_columns and q_columns is None:
        raise PlotError(f"CSV {path}: no position (y1, ...) or orientation (qw, ...) columns")
    demo_q_columns = _quaternion(path, columns, "demo_")
    moving = _moving_columns(path, columns, dimensions)

    def take(indices: list[int] | None) -> np.ndarray | None:
        return data[:, indices] if indices else None

    return RolloutCsv(
        path=path,
        t=t,
        y=take(y_columns),
        demo_y=take(demo_y_columns),
        q=take(q_columns),
        demo_q=take(demo_q_columns),
        moving={n: data[:, indices] for n, indices in moving.items()},
    )


def _parse_row(path: Path, number: int, header: list[str], fields: list[str]) -> list[float]:
    """The numbers of line `number`; PlotError on a wrong count, a non-number or a non-finite."""
    if len(fields) != len(header):
        raise PlotError(
            f"{path}:{number}: {len(fields)} values: expected {len(header)} (as the header row)"
        )
    values = []
    for name, field in zip(header, fields, strict=False):
        try:
            value = float(field)
        except ValueError:
            raise PlotError(f"{path}:{number}: {name} = '{field}': expected a number") from None
        if not math.isfinite(value):
            raise PlotError(f"{path}:{number}: {name} = {field}: expected a finite number")
        values.append(value)
    return values


def _column_index(path: Path, header: list[str]) -> dict[str, int]:
    """Column name -> index; PlotError on a repeated name or without `t`."""
    columns: dict[str, int] = {}
    for index, name in enumerate(header):
        if name in columns:
            raise PlotError(f"CSV {path}: column '{name}' appears twice in the header")
        columns[name] = index
    if "t" not in columns:
        raise PlotError(
            f"CSV {path}: no column 't' in the header row '{','.join(header)[:60]}' "
            "(expected dmp-rollout's t, y1, ...)"
        )
    return columns


def _numbered(path: Path, columns: dict[str, int], prefix: str) -> list[int]:
    """Indices of the columns prefix1, prefix2, ... (consecutive from 1), empty when absent."""
    indices = []
    while f"{prefix}{len(indices) + 1}" in columns:
        indices.append(columns[f"{prefix}{len(indices) + 1}"])
    pattern = re.compile(rf"^{re.escape(prefix)}\d+$")
    extra = sorted(name for name in columns if pattern.match(name) and columns[name] not in indices)
    if extra:
        raise PlotError(
            f"CSV {path}: column '{extra[0]}' without the ones before it: expected "
            f"{prefix}1, {prefix}2, ... numbered from 1 without gaps"
        )
    return indices


def _quaternion(path: Path, columns: dict[str, int], prefix: str) -> list[int] | None:
    """Indices of prefix+qw, qx, qy, qz; None when none is there, PlotError when only some are."""
    names = [prefix + name for name in QUATERNION]
    present = [name in columns for name in names]
    if not any(present):
        return None
    if not all(present):
        missing = [name for name, there in zip(names, present, strict=False) if not there]
        raise PlotError(
            f"CSV {path}: column '{missing[0]}' missing (expected all of {', '.join(names)})"
        )
    return [columns[name] for name in names]


def _moving_columns(path: Path, columns: dict[str, int], dimensions: int) -> dict[int, list[int]]:
    """Obstacle number -> indices of its o<i>_x1..o<i>_xD columns; PlotError on a partial set."""
    found: dict[int, dict[int, int]] = {}
    for name, index in columns.items():
        match = _MOVING_COLUMN.match(name)
        if match:
            found.setdefault(int(match.group(1)), {})[int(match.group(2))] = index
    moving = {}
    for number, by_axis in sorted(found.items()):
        if sorted(by_axis) != list(range(1, dimensions + 1)):
            raise PlotError(
                f"CSV {path}: obstacle {number}: columns o{number}_x{sorted(by_axis)}: expected "
                f"o{number}_x1..o{number}_x{dimensions} (D = {dimensions} position columns)"
            )
        moving[number] = [by_axis[axis] for axis in range(1, dimensions + 1)]
    return moving
