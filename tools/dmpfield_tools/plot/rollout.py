# SPDX-License-Identifier: BSD-3-Clause
"""`tools/plot rollout`: the CSV that dmp-rollout writes (config/README.md "What dmp-rollout
writes") as one PNG. Columns: t; y1..yD (v1..vD are not plotted); qw qx qy qz (wx wy wz are not
plotted); demo_y1..demo_yD, demo_qw..demo_qz; o<i>_x1..o<i>_xD for each moving obstacle i.

Panels: for D = 2 the x-y path of the rollout and the demonstration with start and end markers
and the obstacles, for D = 3 the same in 3-D and in a top (x-y) and a side (x-z) view (the
obstacles' outlines and wireframes: dmpfield_tools.plot.outlines), for other D each dimension
over time; the deviation
|y - y_demo| over time; the clearance to the nearest obstacle surface over time (when obstacles
are known); the quaternion components and the angle to the demonstration over time.
"""

import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.gridspec import GridSpec
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Rectangle

from dmpfield_tools.plot.common import PlotError, save_png
from dmpfield_tools.plot.config_obstacles import ConfigObstacle
from dmpfield_tools.plot.outlines import (
    draw_outline,
    draw_wireframe,
    frame_points,
    near,
    plane_size,
    set_view_limits,
)
from dmpfield_tools.plot.rollout_csv import QUATERNION, RolloutCsv, read_rollout_csv
from dmpfield_tools.plot.shapes import Solid, signed_distance

__all__ = ["RolloutCsv", "plot_rollout", "read_rollout_csv", "rollout_figure"]

_ROLLOUT = "tab:blue"
_DEMO = "0.35"
_OBSTACLE = "tab:red"


@dataclass
class _Track:
    """An obstacle's centre over the rollout's times and its radius (None: unknown), with its
    solid (None: only its centre is known, from the CSV)."""

    number: int
    centre: np.ndarray  # (n, D)
    radius: float | None
    moving: bool
    solid: Solid | None = None

    def distance(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """((n,) signed distance to the surface, (n, D) its nearest point) of the rows of
        `points` at the matching times (to the centre when the radius is unknown)."""
        if self.solid is None:
            return np.linalg.norm(points - self.centre, axis=1), self.centre
        return signed_distance(self.solid, points, self.centre)


def plot_rollout(rollout: RolloutCsv, obstacles: list[ConfigObstacle] | None, out: Path) -> str:
    """Writes the PNG `out`; returns a one-line summary (deviation, clearance, orientation).

    `obstacles` is the config's list (None without --config): static obstacles are only known
    from it; moving ones come from the CSV's o<i> columns, with the config's radius when given.
    """
    fig, summary = rollout_figure(rollout, obstacles)
    save_png(fig, out)
    return summary


def rollout_figure(
    rollout: RolloutCsv, obstacles: list[ConfigObstacle] | None
) -> tuple[plt.Figure, str]:
    """The figure plot_rollout writes and its summary line. An obstacle's drawn artists carry
    the gid "obstacle <number>" (its 1-based place in the config's list)."""
    tracks = _obstacle_tracks(rollout, obstacles)
    summary = _summary(rollout, tracks)
    zoom = _zoom_window(rollout, tracks)
    columns = 3 if zoom is not None else 2
    position_rows = 0
    if rollout.y is not None:
        dimensions = rollout.y.shape[1]
        panels = dimensions + (rollout.demo_y is not None)
        # D = 3: the 3-D path (two rows), then its top and side views (one row).
        position_rows = {2: 2, 3: 3}.get(dimensions, math.ceil(panels / 2))
    rows = position_rows + (rollout.q is not None)
    fig = plt.figure(figsize=(6.5 * columns, 3.7 * rows + 1.1), layout="constrained")
    grid = fig.add_gridspec(rows, columns)
    if rollout.y is not None:
        if rollout.y.shape[1] in (2, 3):
            _plot_path_panels(fig, grid, rollout, tracks, zoom)
        else:
            _plot_dimension_panels(fig, grid, rollout)
    if rollout.q is not None:
        _plot_orientation_panels(fig, grid, rows - 1, rollout)
    units = ["t in s"]
    if rollout.y is not None:
        units.insert(0, "positions in the demonstration's units (m for the robot experiments)")
    if rollout.q is not None:
        units.append("angles in rad")
    units = ", ".join(units)
    fig.suptitle(f"dmp-rollout: {rollout.path.name}\n{summary}\n{units}", fontsize=11)
    return fig, summary


def _obstacle_tracks(rollout: RolloutCsv, obstacles: list[ConfigObstacle] | None) -> list[_Track]:
    """The config's obstacles and the CSV's moving ones, as centres over the rollout's times."""
    if rollout.y is None:
        return []
    dimensions = rollout.y.shape[1]
    tracks = []
    for number, obstacle in enumerate(obstacles or [], start=1):
        if len(obstacle.position) != dimensions:
            raise PlotError(
                f"config obstacles[{number - 1}].position has {len(obstacle.position)} numbers: "
                f"expected {dimensions}, as the CSV's y1..y{dimensions}"
            )
        centre = rollout.moving.get(number)
        if centre is None:
            centre = np.asarray(obstacle.position) + np.outer(rollout.t, obstacle.velocity)
        moving = any(obstacle.velocity)
        tracks.append(_Track(number, centre, obstacle.radius, moving, obstacle.solid))
    known = len(tracks)
    for number, centre in sorted(rollout.moving.items()):
        if number > known:
            tracks.append(_Track(number, centre, None, True))
    return tracks


def _clearance(points: np.ndarray, tracks: list[_Track]) -> np.ndarray:
    """(n,) distance of each point to the nearest obstacle surface (centre when radius unknown)."""
    return np.min([track.distance(points)[0] for track in tracks], axis=0)


def _closest_approach(rollout: RolloutCsv, tracks: list[_Track]) -> tuple[int, _Track] | None:
    """The row of the smallest clearance and the obstacle nearest then; None without obstacles."""
    if not tracks:
        return None
    row = int(np.argmin(_clearance(rollout.y, tracks)))
    return row, _nearest_track(rollout.y, tracks, row)


def _nearest_track(points: np.ndarray, tracks: list[_Track], row: int) -> _Track:
    """The obstacle whose surface is nearest to points[row]."""
    return min(tracks, key=lambda tr: tr.distance(points)[0][row])


def _nearest_point(points: np.ndarray, track: _Track, row: int) -> np.ndarray:
    """Where the closest-approach segment from points[row] ends: a sphere's centre (as before
    shapes), another solid's nearest surface point."""
    if track.solid is None or track.solid.kind == "sphere":
        return track.centre[row]
    return np.atleast_2d(track.distance(points)[1])[row]


def _zoom_window(rollout: RolloutCsv, tracks: list[_Track]) -> tuple[np.ndarray, float] | None:
    """Centre and half-width of a 2-D close-up of the closest approach, None when there is no
    obstacle or it would show most of the path anyway."""
    if rollout.y is None or rollout.y.shape[1] != 2:
        return None
    closest = _closest_approach(rollout, tracks)
    if closest is None:
        return None
    row, track = closest
    y, centre = rollout.y[row], track.centre[row]
    half = 2.5 * max(np.linalg.norm(y - centre), track.radius or 0.0)
    if rollout.demo_y is not None:
        half = max(half, 2.0 * np.max(np.linalg.norm(rollout.y - rollout.demo_y, axis=1)))
    extent = np.max(np.ptp(np.vstack([rollout.y, centre]), axis=0))
    if half <= 0.0 or half > 0.3 * extent:
        return None
    return 0.5 * (y + centre), half


def _angle_to(q: np.ndarray, q_ref: np.ndarray) -> np.ndarray:
    """(n,) rotation angle (rad) of conj(q_ref) q, by atan2 so that tiny angles stay accurate."""
    w = q[:, 0] * q_ref[:, 0] + np.sum(q[:, 1:] * q_ref[:, 1:], axis=1)
    vector = q_ref[:, :1] * q[:, 1:] - q[:, :1] * q_ref[:, 1:] - np.cross(q_ref[:, 1:], q[:, 1:])
    return 2.0 * np.arctan2(np.linalg.norm(vector, axis=1), np.abs(w))


def _summary(rollout: RolloutCsv, tracks: list[_Track]) -> str:
    """One line: the largest deviation, the smallest clearance and the largest angle to the demo."""
    parts = [f"{len(rollout.t)} rows, t = {rollout.t[0]:g}..{rollout.t[-1]:g} s"]
    if rollout.y is not None and rollout.demo_y is not None:
        deviation = np.linalg.norm(rollout.y - rollout.demo_y, axis=1)
        k = int(np.argmax(deviation))
        parts.append(f"max |y - y_demo| {deviation[k]:.4g} at t = {rollout.t[k]:.3f} s")
    if tracks:
        clearance = _clearance(rollout.y, tracks)
        k = int(np.argmin(clearance))
        text = f"min clearance {clearance[k]:.4g} at t = {rollout.t[k]:.3f} s"
        if rollout.demo_y is not None:
            text += f" (demonstration {np.min(_clearance(rollout.demo_y, tracks)):.4g})"
        parts.append(text)
    if rollout.q is not None and rollout.demo_q is not None:
        parts.append(f"max angle to demo {np.max(_angle_to(rollout.q, rollout.demo_q)):.3g} rad")
    return "; ".join(parts)


def _plot_path_panels(
    fig: plt.Figure,
    grid: GridSpec,
    rollout: RolloutCsv,
    tracks: list[_Track],
    zoom: tuple[np.ndarray, float] | None,
) -> None:
    """The 2-D or 3-D path (two rows), its close-up (2-D, optional), then deviation and clearance
    over time in the last column; for D = 3 the top and side views in the third row."""
    t = rollout.t
    right = [
        kind
        for kind, shown in (("deviation", rollout.demo_y is not None), ("clearance", bool(tracks)))
        if shown
    ]
    three_d = rollout.y.shape[1] == 3
    ax = fig.add_subplot(
        grid[0:2, 0] if right else grid[0:2, :], projection="3d" if three_d else None
    )
    closest = _closest_approach(rollout, tracks)
    _draw_path(ax, rollout, tracks, closest, three_d)
    ax.legend(fontsize=8, loc="best")
    if three_d:
        ax.set_title("Path in 3-D: rollout vs demonstration")
        _plot_views(fig, grid, rollout, tracks, closest)
    else:
        ax.set_title("Path: rollout vs demonstration")
    if zoom is not None:
        centre, half = zoom
        ax.add_patch(Rectangle(centre - half, 2 * half, 2 * half, fill=False, ls=":", color="0.3"))
        close_up = fig.add_subplot(grid[0:2, 1])
        _draw_path(close_up, rollout, tracks, closest, three_d)
        close_up.set_xlim(centre[0] - half, centre[0] + half)
        close_up.set_ylim(centre[1] - half, centre[1] + half)
        close_up.set_aspect("equal", adjustable="box")
        close_up.set_title("Close-up of the closest approach (dotted box)")

    cells = [grid[0:2, -1]] if len(right) == 1 else [grid[0, -1], grid[1, -1]]
    for kind, cell in zip(right, cells, strict=False):
        axis = fig.add_subplot(cell)
        if kind == "deviation":
            _plot_deviation(axis, rollout)
        else:
            _plot_clearance(axis, rollout, tracks)
        if closest is not None:
            axis.axvline(t[closest[0]], color="black", lw=0.8, ls=":", label="closest approach")
        axis.legend(fontsize=8)


def _draw_path(
    ax: Axes,
    rollout: RolloutCsv,
    tracks: list[_Track],
    closest: tuple[int, _Track] | None,
    three_d: bool,
) -> None:
    """Rollout, demonstration, start and end, obstacles and the closest approach on `ax`."""
    y, t = rollout.y, rollout.t
    if rollout.demo_y is not None:
        ax.plot(*rollout.demo_y.T, "--", color=_DEMO, lw=1.5, label="demonstration")
    ax.plot(*y.T, color=_ROLLOUT, lw=2, label="rollout")
    ax.plot(*y[:1].T, "o", color="tab:green", ms=9, label="start y(0)", zorder=5)
    ax.plot(*y[-1:].T, "*", color="black", ms=13, label=f"end y({t[-1]:g} s)", zorder=5)
    frame = _track_frame(rollout, tracks) if three_d else None
    for track in tracks:
        _draw_obstacle(ax, track, closest[0] if closest else None, three_d, frame)
    if closest is not None:
        row, track = closest
        segment = np.stack([y[row], _nearest_point(y, track, row)])
        clearance = _clearance(y, tracks)[row]
        ax.plot(
            *segment.T,
            "-",
            color="black",
            lw=1.2,
            label=f"closest approach: clearance {clearance:.3g} at t = {t[row]:.2f} s",
        )
        ax.plot(*y[row : row + 1].T, ".", color="black", ms=8)
        if rollout.demo_y is not None:
            demo_clearance = _clearance(rollout.demo_y, tracks)
            row = int(np.argmin(demo_clearance))
            nearest = _nearest_track(rollout.demo_y, tracks, row)
            segment = np.stack([rollout.demo_y[row], _nearest_point(rollout.demo_y, nearest, row)])
            ax.plot(
                *segment.T,
                ":",
                color=_DEMO,
                lw=1.2,
                label=f"demonstration's closest: {demo_clearance[row]:.3g} at t = {t[row]:.2f} s",
            )
    ax.set_xlabel("y1")
    ax.set_ylabel("y2")
    if three_d:
        ax.set_zlabel("y3")
        _frame_3d(
            ax,
            [y]
            + ([rollout.demo_y] if rollout.demo_y is not None else [])
            + [track.centre for track in tracks],
        )
    else:
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)


def _track_frame(rollout: RolloutCsv, tracks: list[_Track]) -> np.ndarray:
    """(m, 3) what the 3-D panel and the views frame: the paths, the centres' paths and the
    solids' cores (outlines.frame_points)."""
    paths = [rollout.y] + ([rollout.demo_y] if rollout.demo_y is not None else [])
    paths += [track.centre for track in tracks]
    return frame_points(paths, [track.solid for track in tracks if track.solid is not None])


def _drawn_solid(track: _Track, closest: int | None) -> tuple[Solid, np.ndarray]:
    """A track's solid where it is drawn (at the closest approach when moving, else at t = 0)
    and that centre."""
    if track.moving:
        at = track.centre[closest if closest is not None else -1]
    else:
        at = track.centre[0]
    return track.solid.moved(at), at


def _plot_views(
    fig: plt.Figure,
    grid: GridSpec,
    rollout: RolloutCsv,
    tracks: list[_Track],
    closest: tuple[int, _Track] | None,
) -> None:
    """The 3-D rollout's top view (x-y) and side view (x-z) with the obstacles' outlines."""
    frame = _track_frame(rollout, tracks)
    size = plane_size(frame)
    row = closest[0] if closest is not None else None
    for column, (axes_pair, title) in enumerate(
        (((0, 1), "Top view (x-y)"), ((0, 2), "Side view (x-z)"))
    ):
        ax = fig.add_subplot(grid[2, column])
        i, j = axes_pair
        if rollout.demo_y is not None:
            ax.plot(rollout.demo_y[:, i], rollout.demo_y[:, j], "--", color=_DEMO, lw=1.5)
        ax.plot(rollout.y[:, i], rollout.y[:, j], color=_ROLLOUT, lw=2)
        ax.plot(rollout.y[0, i], rollout.y[0, j], "o", color="tab:green", ms=8)
        ax.plot(rollout.y[-1, i], rollout.y[-1, j], "*", color="black", ms=11)
        for track in tracks:
            gid = f"obstacle {track.number}"
            if track.solid is None:
                ax.plot(track.centre[:, i], track.centre[:, j], ":", color=_OBSTACLE, gid=gid)
                continue
            solid, _ = _drawn_solid(track, row)
            centres = track.centre if track.moving else None
            draw_outline(ax, near(solid, frame), axes_pair, size, gid, gid, centres)
        set_view_limits(ax, frame, axes_pair)
        ax.set_xlabel(f"y{i + 1}")
        ax.set_ylabel(f"y{j + 1}")
        ax.set_title(title)


def _frame_3d(ax: Axes, point_sets: list[np.ndarray]) -> None:
    """Limits around the points with equal scales on the axes (an axis thinner than a quarter of
    the widest is widened to it), zoomed out so the tick labels fit the panel."""
    points = np.vstack(point_sets)
    low, high = points.min(axis=0), points.max(axis=0)
    span = np.maximum(high - low, 0.25 * np.max(high - low))
    middle = 0.5 * (low + high)
    ax.set_xlim(middle[0] - 0.55 * span[0], middle[0] + 0.55 * span[0])
    ax.set_ylim(middle[1] - 0.55 * span[1], middle[1] + 0.55 * span[1])
    ax.set_zlim(middle[2] - 0.55 * span[2], middle[2] + 0.55 * span[2])
    ax.set_box_aspect(span, zoom=0.85)


def _draw_obstacle(
    ax: Axes, track: _Track, closest: int | None, three_d: bool, frame: np.ndarray | None = None
) -> None:
    """A static obstacle as a circle/sphere (a cross for a point) or its solid's wireframe (3-D);
    a moving one as its centre's path, drawn at its position at the closest approach."""
    radius = track.radius or 0.0
    if track.radius is None:
        size = "radius unknown"
    elif track.solid is not None:
        size = track.solid.describe()
    else:
        size = "point" if radius == 0.0 else f"r = {radius:g}"
    if track.moving:
        ax.plot(
            *track.centre.T,
            ":",
            color=_OBSTACLE,
            lw=1.5,
            label=f"obstacle {track.number} centre path ({size})",
        )
        ax.plot(
            *track.centre[:1].T,
            "s",
            color=_OBSTACLE,
            mfc="none",
            ms=7,
            label=f"obstacle {track.number} at t = 0",
        )
        at = track.centre[closest if closest is not None else -1]
        ax.plot(
            *at[:, None],
            "x",
            color=_OBSTACLE,
            ms=9,
            mew=2,
            label=f"obstacle {track.number} at the closest approach",
        )
    else:
        at = track.centre[0]
        ax.plot(
            *at[:, None],
            "x",
            color=_OBSTACLE,
            ms=9,
            mew=2,
            label=f"obstacle {track.number} ({size})",
        )
    if track.solid is not None and track.solid.kind != "sphere":
        # A plane's square as wide as the panel's frame, around its point nearest to its middle.
        frame = frame if frame is not None else np.vstack([at[None, :]])
        solid = near(track.solid.moved(at), frame)
        draw_wireframe(ax, solid, plane_size(frame), f"obstacle {track.number}")
    elif radius > 0.0:
        _draw_ball(ax, at, radius, three_d).set_gid(f"obstacle {track.number}")


def _draw_ball(ax: Axes, centre: np.ndarray, radius: float, three_d: bool) -> Artist:
    """A filled circle (2-D) or a wireframe sphere (3-D) of `radius` around `centre`."""
    if not three_d:
        return ax.add_patch(
            Circle(centre, radius, facecolor=_OBSTACLE, alpha=0.25, edgecolor=_OBSTACLE)
        )
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi, 13))
    return ax.plot_wireframe(
        centre[0] + radius * np.cos(u) * np.sin(v),
        centre[1] + radius * np.sin(u) * np.sin(v),
        centre[2] + radius * np.cos(v),
        color=_OBSTACLE,
        lw=0.5,
        alpha=0.6,
    )


def _plot_with_maximum(
    ax: Axes, t: np.ndarray, values: np.ndarray, label: str, unit: str, ylabel: str, title: str
) -> None:
    """`values` over time `t` with their maximum marked ("max <value><unit> at <t> s")."""
    k = int(np.argmax(values))
    ax.plot(t, values, color=_ROLLOUT, label=label)
    ax.plot(
        t[k], values[k], "o", color=_ROLLOUT, label=f"max {values[k]:.3g}{unit} at {t[k]:.2f} s"
    )
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)


def _plot_deviation(ax: Axes, rollout: RolloutCsv) -> None:
    """|y - y_demo| over time, its maximum marked."""
    deviation = np.linalg.norm(rollout.y - rollout.demo_y, axis=1)
    _plot_with_maximum(
        ax,
        rollout.t,
        deviation,
        "|y − y_demo|",
        "",
        "|y − y_demo|",
        "Deviation from the demonstration (at the same phase)",
    )


def _plot_clearance(ax: Axes, rollout: RolloutCsv, tracks: list[_Track]) -> None:
    """Distance to the nearest obstacle surface over time, for the rollout and the demonstration."""
    clearance = _clearance(rollout.y, tracks)
    k = int(np.argmin(clearance))
    if rollout.demo_y is not None:
        ax.plot(
            rollout.t, _clearance(rollout.demo_y, tracks), "--", color=_DEMO, label="demonstration"
        )
    ax.plot(rollout.t, clearance, color=_ROLLOUT, label="rollout")
    ax.plot(
        rollout.t[k],
        clearance[k],
        "o",
        color=_ROLLOUT,
        label=f"min {clearance[k]:.3g} at {rollout.t[k]:.2f} s",
    )
    ax.axhline(0.0, color=_OBSTACLE, lw=1, label="surface (contact)")
    unknown = any(track.radius is None for track in tracks)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("|y − o| − r" if not unknown else "|y − o| (radius unknown)")
    if unknown:
        ax.set_title("Distance to the nearest obstacle centre (radius unknown: pass --config)")
    else:
        ax.set_title("Clearance to the nearest obstacle surface")
    ax.grid(alpha=0.3)


def _plot_dimension_panels(fig: plt.Figure, grid: GridSpec, rollout: RolloutCsv) -> None:
    """Each position dimension over time vs the demonstration, then the deviation."""
    dimensions = rollout.y.shape[1]
    for i in range(dimensions):
        ax = fig.add_subplot(grid[i // 2, i % 2])
        if rollout.demo_y is not None:
            ax.plot(rollout.t, rollout.demo_y[:, i], "--", color=_DEMO, label="demonstration")
        ax.plot(rollout.t, rollout.y[:, i], color=_ROLLOUT, label="rollout")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(f"y{i + 1}")
        ax.set_title(f"Dimension {i + 1} over time")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    if rollout.demo_y is not None:
        ax = fig.add_subplot(grid[dimensions // 2, dimensions % 2])
        _plot_deviation(ax, rollout)
        ax.legend(fontsize=8)


def _plot_orientation_panels(
    fig: plt.Figure, grid: GridSpec, row: int, rollout: RolloutCsv
) -> None:
    """Quaternion components over time vs the demonstration, and the angle between them."""
    ax = fig.add_subplot(grid[row, :-1] if rollout.demo_q is not None else grid[row, :])
    colours = ("tab:blue", "tab:orange", "tab:green", "tab:purple")
    for i, (_name, colour) in enumerate(zip(QUATERNION, colours, strict=False)):
        if rollout.demo_q is not None:
            ax.plot(rollout.t, rollout.demo_q[:, i], "--", color=colour, lw=1.2, alpha=0.7)
        ax.plot(rollout.t, rollout.q[:, i], color=colour, lw=1.8)
    handles = [
        Line2D([], [], color=c, lw=2, label=n) for n, c in zip(QUATERNION, colours, strict=False)
    ]
    handles.append(Line2D([], [], color="black", lw=1.8, label="rollout"))
    if rollout.demo_q is not None:
        handles.append(Line2D([], [], color="black", ls="--", lw=1.2, label="demonstration"))
    ax.legend(handles=handles, fontsize=8, ncol=2)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("quaternion component")
    ax.set_title("Orientation [w, x, y, z] over time")
    ax.grid(alpha=0.3)
    if rollout.demo_q is None:
        return
    ax = fig.add_subplot(grid[row, -1])
    _plot_with_maximum(
        ax,
        rollout.t,
        _angle_to(rollout.q, rollout.demo_q),
        "angle(q_demo⁻¹ q)",
        " rad",
        "angle (rad)",
        "Orientation deviation from the demonstration",
    )
    ax.legend(fontsize=8)
