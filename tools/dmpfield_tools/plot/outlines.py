# SPDX-License-Identifier: BSD-3-Clause
"""Drawing the obstacles' solids (dmpfield_tools.plot.shapes) into matplotlib panels, for both
modes of tools/plot: a 2-D view of two world axes (the top view x-y, the side view x-z) gets
each solid's projection outline, filled and translucent, or a plane's trace as a line (a plane
parallel to the view: a cross at its point); a 3-D panel gets each solid's wireframe. A plane is
drawn as large as the panels' frame (`plane_size`), around its point nearest to the frame's
middle, so that it does not reach far outside it. An obstacle's artists carry the gid given
(tools/plot's tests find them by it).
"""

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Polygon

from dmpfield_tools.plot.shapes import Solid, outline_2d, wireframe_3d

COLOUR = "tab:red"
AXIS_NAMES = ("x", "y", "z")


def frame_points(paths: Sequence[np.ndarray], solids: Sequence[Solid]) -> np.ndarray:
    """(m, 3) the points a workspace panel frames: the paths and each solid's core widened by
    its radius (a plane's point only: its square and trace are drawn to the frame's size)."""
    points = [np.asarray(p, dtype=float).reshape(-1, 3) for p in paths]
    for solid in solids:
        if solid.kind == "plane":
            points.append(solid.plane_point()[None, :])
        else:
            core = solid.core_points()
            points += [core + solid.radius, core - solid.radius]
    return np.vstack(points)


def plane_size(points: np.ndarray) -> float:
    """The side of a plane's square (and the length of its trace) for panels framing `points`."""
    return 1.2 * max(float(np.max(np.ptp(points, axis=0))), 0.2)


def near(solid: Solid, points: np.ndarray) -> Solid:
    """A plane with its point moved to the plane's point nearest to the middle of `points`;
    any other solid as it is."""
    if solid.kind != "plane":
        return solid
    middle = 0.5 * (points.min(axis=0) + points.max(axis=0))
    n = np.asarray(solid.normal, dtype=float)
    return solid.moved(middle - np.dot(middle - solid.centre, n) * n)


def set_view_limits(ax: Axes, points: np.ndarray, axes_pair: tuple[int, int]) -> None:
    """A square window around the points in the view of world axes `axes_pair`, equal scales."""
    i, j = axes_pair
    low, high = points[:, [i, j]].min(axis=0), points[:, [i, j]].max(axis=0)
    middle, half = 0.5 * (low + high), 0.55 * max(float(np.max(high - low)), 0.1)
    ax.set_xlim(middle[0] - half, middle[0] + half)
    ax.set_ylim(middle[1] - half, middle[1] + half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(f"{AXIS_NAMES[i]} (m)")
    ax.set_ylabel(f"{AXIS_NAMES[j]} (m)")
    ax.grid(alpha=0.3)


def draw_outline(
    ax: Axes,
    solid: Solid,
    axes_pair: tuple[int, int],
    size: float,
    gid: str,
    label: str,
    centres: np.ndarray | None = None,
) -> None:
    """The solid's outline in a 2-D view and, when `centres` (m, 3) moved, its centre's path."""
    outline = outline_2d(solid, axes_pair, size)
    if outline is None:  # a plane parallel to the view
        point = solid.plane_point()[list(axes_pair)]
        ax.plot(*point, "+", color=COLOUR, ms=9, gid=gid, label=label + " (parallel to view)")
    elif solid.kind == "plane":
        ax.plot(*outline.T, "-", color=COLOUR, lw=2, gid=gid, label=label)
    else:
        patch = Polygon(
            outline, closed=True, facecolor=COLOUR, alpha=0.25, edgecolor=COLOUR, label=label
        )
        patch.set_gid(gid)
        ax.add_patch(patch)
    if centres is not None and len(centres) > 1 and np.ptp(centres, axis=0).max() > 0:
        i, j = axes_pair
        ax.plot(centres[:, i], centres[:, j], ":", color=COLOUR, lw=1.2)


def draw_wireframe(ax: Axes, solid: Solid, size: float, gid: str) -> None:
    """The solid's wireframe in a 3-D panel."""
    for line in wireframe_3d(solid, size):
        ax.plot(*line.T, color=COLOUR, lw=0.7, alpha=0.8, gid=gid)
