# SPDX-License-Identifier: BSD-3-Clause
"""`tools/plot log`: an LCM log of the running system (lcm-logger, tools/launch --log) as one PNG
(the text summary and the reading of the log: dmpfield_tools.plot.lcm_log_data).

Panels over message time (utime, from the first message): flange desired vs measured position;
goal position and orientation errors and the tracking error; clearance (planner and simulator,
"no obstacle" is left out) with contacts; joint speeds |qd_i| / limit_i, the limits from the
arm's URDF; tick compute time and period error. The planner's state (from planner_state_t's
constants) shades every panel. Below them, the workspace: the flange's path (desired and measured)
and the obstacles of the log (PLANNER_OBSTACLES, else OBSTACLES; dmpfield_tools.plot.shapes) in a
top view (x-y), a side view (x-z) and in 3-D: each obstacle's outline (its projection's, a
plane's trace as a line) in the two views and its wireframe in 3-D, where it was in the last
message that holds it, and its centre's path when it moved.
"""

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from dmpfield_tools.messages import state_name
from dmpfield_tools.plot.common import save_png
from dmpfield_tools.plot.lcm_log_data import (
    LcmLog,
    PlannerSeries,
    StatusSeries,
    duration,
    read_lcm_log,
    state_spans,
    summarize,
    tracking_error,
    velocity_ratio,
)
from dmpfield_tools.plot.outlines import (
    COLOUR,
    draw_outline,
    draw_wireframe,
    frame_points,
    near,
    plane_size,
    set_view_limits,
)
from dmpfield_tools.plot.rollout import _frame_3d

__all__ = ["LcmLog", "lcm_log_figure", "plot_lcm_log", "read_lcm_log", "summarize"]

# The shading of each planner state, by name (planner_state_t's constants give the codes).
_STATE_COLOURS = {
    "waiting": "0.85",
    "approaching": "tab:orange",
    "running": "tab:green",
    "done": "tab:blue",
    "fault": "tab:red",
    "holding": "tab:purple",
    "stalled": "tab:brown",
    "goal_blocked": "tab:pink",
}
_AXES = ("x", "y", "z")
_AXIS_COLOURS = ("tab:blue", "tab:orange", "tab:green")


def _state_colour(state: int) -> str:
    """The shading colour of a planner state (grey for an unknown one)."""
    return _STATE_COLOURS.get(state_name(state), "0.5")


def plot_lcm_log(data: LcmLog, out: Path) -> None:
    """Writes the panels (module comment) into the PNG `out`."""
    save_png(lcm_log_figure(data), out)


def lcm_log_figure(data: LcmLog) -> plt.Figure:
    """The figure plot_lcm_log writes. The workspace panels are titled "Top view (x-y)", "Side
    view (x-z)" and "Workspace in 3-D"; an obstacle's artists there have the gid "obstacle <id>".
    """
    planner, status = data.planner, data.status
    workspace = bool(data.obstacles) or (planner is not None and _has_path(planner))
    fig = plt.figure(figsize=(13, 18 + 5 * workspace), layout="constrained")
    grid = fig.add_gridspec(5 + workspace, 3, height_ratios=[1] * 5 + [1.5] * workspace)
    axes = [fig.add_subplot(grid[0, :])]
    axes += [fig.add_subplot(grid[k, :], sharex=axes[0]) for k in range(1, 5)]
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    _plot_positions(axes[0], planner)
    _plot_errors(axes[1], planner)
    _plot_clearance(axes[2], planner, status)
    _plot_joint_speeds(axes[3], status)
    _plot_timing(axes[4], planner)
    if planner is not None:
        for ax in axes:
            for state, begin, end in state_spans(planner):
                ax.axvspan(begin, end, color=_state_colour(state), alpha=0.08, lw=0)
        shown = sorted(set(int(s) for s in np.unique(planner.state)))
        fig.legend(
            handles=[
                Patch(color=_state_colour(s), alpha=0.3, label=f"planner {state_name(s)}")
                for s in shown
            ],
            loc="outside upper right",
            ncol=len(shown),
            fontsize=9,
        )
    axes[-1].set_xlim(0.0, duration(data))
    axes[-1].set_xlabel("t (s): message utime since the log's first message")
    title = f"LCM log: {data.path.name}"
    if planner is not None and planner.first_fault:
        title += f"  (planner fault: {planner.first_fault})"
    if planner is not None and planner.stalls:
        t, code, reason = planner.stalls[0]
        title += f"  (planner {state_name(code)} at {t:.1f} s: {reason})"
    fig.suptitle(title, fontsize=12, x=0.02, ha="left")
    if workspace:
        _plot_workspace(fig, grid, data)
    return fig


def _has_path(planner: PlannerSeries) -> bool:
    return not np.all(np.isnan(planner.measured_position))


def _plot_workspace(fig: plt.Figure, grid: object, data: LcmLog) -> None:
    """The flange's path and the obstacles in the top and side views and in 3-D."""
    planner = data.planner
    paths = []
    if planner is not None:
        paths = [
            (planner.desired_position, "--", "flange desired"),
            (planner.measured_position, "-", "flange measured"),
        ]
        paths = [(p[~np.isnan(p).any(axis=1)], s, n) for p, s, n in paths]
        paths = [(p, s, n) for p, s, n in paths if len(p)]
    points = frame_points(
        [p for p, _, _ in paths] + [o.centres for o in data.obstacles],
        [o.solid for o in data.obstacles],
    )
    size = plane_size(points)
    solids = {o.id: near(o.solid, points) for o in data.obstacles}
    for column, (axes_pair, title) in enumerate(
        (((0, 1), "Top view (x-y)"), ((0, 2), "Side view (x-z)"))
    ):
        ax = fig.add_subplot(grid[5, column])
        i, j = axes_pair
        for path, style, name in paths:
            ax.plot(path[:, i], path[:, j], style, color="tab:blue", lw=1.5, label=name)
        if paths:
            start = paths[-1][0][0]
            ax.plot(start[i], start[j], "o", color="tab:green", label="start")
        for o in data.obstacles:
            label = f"obstacle {o.id}: {o.solid.describe()}"
            draw_outline(ax, solids[o.id], axes_pair, size, f"obstacle {o.id}", label, o.centres)
        set_view_limits(ax, points, axes_pair)
        ax.set_title(title)
        if column == 0:
            fig.legend(
                *ax.get_legend_handles_labels(), loc="outside lower center", ncol=3, fontsize=9
            )
    ax = fig.add_subplot(grid[5, 2], projection="3d")
    for path, style, name in paths:
        ax.plot(*path.T, style, color="tab:blue", lw=1.5, label=name)
    for o in data.obstacles:
        draw_wireframe(ax, solids[o.id], size, f"obstacle {o.id}")
        if len(o.centres) > 1 and np.ptp(o.centres, axis=0).max() > 0:
            ax.plot(*o.centres.T, ":", color=COLOUR, lw=1.2)
    _frame_3d(ax, [points])
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title("Workspace in 3-D")


def _no_data(ax: Axes, channel: str, title: str) -> None:
    """A titled panel saying that the log has no messages on `channel`."""
    ax.set_title(title)
    ax.text(
        0.5,
        0.5,
        f"no {channel} messages in the log",
        ha="center",
        va="center",
        transform=ax.transAxes,
        color="0.4",
    )


def _plot_positions(ax: Axes, planner: PlannerSeries | None) -> None:
    title = "Flange position: desired (DMP) vs measured (forward kinematics), world frame"
    if planner is None:
        _no_data(ax, "PLANNER_STATE", title)
        return
    for i, (_axis, colour) in enumerate(zip(_AXES, _AXIS_COLOURS, strict=False)):
        ax.plot(planner.t, planner.desired_position[:, i], "--", color=colour, lw=1.5)
        ax.plot(planner.t, planner.measured_position[:, i], color=colour, lw=1.2, alpha=0.8)
    handles = [
        Line2D([], [], color=c, lw=2, label=a) for a, c in zip(_AXES, _AXIS_COLOURS, strict=False)
    ]
    handles += [
        Line2D([], [], color="black", ls="--", label="desired"),
        Line2D([], [], color="black", label="measured"),
    ]
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))
    ax.set_ylabel("position (m)")
    ax.set_title(title)
    ax.grid(alpha=0.3)


def _plot_errors(ax: Axes, planner: PlannerSeries | None) -> None:
    title = "Goal errors and tracking error (log scale)"
    if planner is None:
        _no_data(ax, "PLANNER_STATE", title)
        return
    tracking = tracking_error(planner)
    ax.semilogy(
        planner.t, planner.goal_position_error, color="tab:blue", label="goal position error (m)"
    )
    ax.semilogy(
        planner.t,
        planner.goal_orientation_error,
        color="tab:purple",
        label="goal orientation error (rad)",
    )
    ax.semilogy(
        planner.t, tracking, color="tab:gray", lw=1, label="tracking |p_desired − p_measured| (m)"
    )
    ax.set_ylabel("error (m or rad)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))


def _plot_clearance(ax: Axes, planner: PlannerSeries | None, status: StatusSeries | None) -> None:
    ax.set_title("Clearance to the nearest obstacle surface (negative: overlapping)")
    plotted = False
    if planner is not None and not np.all(np.isnan(planner.min_clearance)):
        ax.plot(
            planner.t,
            planner.min_clearance,
            color="tab:blue",
            lw=2,
            label="planner: flange (PLANNER_STATE.min_clearance)",
        )
        plotted = True
    if status is not None:
        sim = (
            (status.flange_clearance, "tab:cyan", "sim: flange origin"),
            (status.arm_clearance, "tab:orange", "sim: whole arm (links)"),
        )
        for values, colour, label in sim:
            if not np.all(np.isnan(values)):
                ax.plot(status.t, values, "--", color=colour, lw=1.5, label=label)
                plotted = True
        touching = status.num_contacts > 0
        if np.any(touching):
            ax.plot(
                status.t[touching],
                np.zeros(np.count_nonzero(touching)),
                "|",
                color="tab:red",
                ms=12,
                label="sim: contact in the step",
            )
            plotted = True
    if not plotted:
        ax.text(
            0.5,
            0.5,
            "no obstacle in the log",
            ha="center",
            va="center",
            transform=ax.transAxes,
            color="0.4",
        )
        return
    ax.axhline(0.0, color="tab:red", lw=1)
    ax.set_ylabel("clearance (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))


def _plot_joint_speeds(ax: Axes, status: StatusSeries | None) -> None:
    if status is None:
        _no_data(ax, "IIWA_STATUS", "Joint speeds")
        return
    ratio = velocity_ratio(status)
    colours = plt.get_cmap("tab10").colors
    if ratio is None:
        ax.set_title("Joint speeds |qd_i| (estimated)")
        for i in range(status.joint_velocity.shape[1]):
            ax.plot(
                status.t,
                np.abs(status.joint_velocity[:, i]),
                color=colours[i % 10],
                label=f"joint {i + 1}",
            )
        ax.set_ylabel("|qd_i| (rad/s)")
    else:
        ax.set_title("Joint speeds relative to the URDF's limits: |qd_i| / limit_i, qd estimated")
        for i in range(ratio.shape[1]):
            ax.plot(
                status.t,
                ratio[:, i],
                color=colours[i],
                lw=1.2,
                label=f"joint {i + 1} (limit {status.velocity_limits[i]:.3f} rad/s)",
            )
        ax.axhline(1.0, color="black", lw=1, ls="--", label="limit")
        ax.set_ylabel("|qd_i| / limit_i")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))


def _plot_timing(ax: Axes, planner: PlannerSeries | None) -> None:
    title = "Planner tick: compute time and period error"
    if planner is None:
        _no_data(ax, "PLANNER_STATE", title)
        return
    ax.plot(planner.t, planner.tick_compute_us, color="tab:blue", lw=0.8, label="tick compute time")
    ax.plot(
        planner.t,
        planner.period_error_us,
        color="tab:orange",
        lw=0.8,
        label="period error (actual − nominal)",
    )
    if len(planner.t) > 1:
        title += f" (median tick spacing {1e6 * float(np.median(np.diff(planner.t))):.0f} us)"
    ax.set_ylabel("time (us)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))
