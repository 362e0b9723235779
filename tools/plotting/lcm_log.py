"""`tools/plot log`: an LCM log of the running system (lcm-logger, tools/launch --log) as one PNG
and a text summary. Reads the channels PLANNER_STATE (dmpfield.planner_state_t) and IIWA_STATUS
(dmpfield.iiwa_status_t) with the Python types generated into <build>/python, <build> being
$DMPFIELD_BUILD or <repo>/build; the other channels are counted only.

Panels over message time (utime, from the first message): flange desired vs measured position;
goal position and orientation errors and the tracking error; clearance (planner and simulator,
"no obstacle" is left out) with contacts; joint speeds |qd_i| / limit_i, the limits from the
arm's URDF; tick compute time and period error. The planner's state (from planner_state_t's
constants) shades every panel.
"""

from collections import Counter
from dataclasses import dataclass
from pathlib import Path
import struct

import lcm
import matplotlib.pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
import numpy as np

from dmpfield_py.arm import UrdfError, load_arm
from dmpfield_py.messages import clearances, lcm_types, state_codes, state_name
from plotting.common import PlotError, require_file, save_png

# The shading of each planner state, by name (planner_state_t's constants give the codes).
_STATE_COLOURS = {
    "waiting": "0.85",
    "approaching": "tab:orange",
    "running": "tab:green",
    "done": "tab:blue",
    "fault": "tab:red",
    "holding": "tab:purple",
}
_AXES = ("x", "y", "z")
_AXIS_COLOURS = ("tab:blue", "tab:orange", "tab:green")


@dataclass
class PlannerSeries:
    """PLANNER_STATE over time, n messages in log order."""

    t: np.ndarray  # (n,) s since the log's first message
    state: np.ndarray  # (n,) planner_state_t.WAITING ... FAULT
    first_fault: str  # reason of the first FAULT, "" without one
    desired_position: np.ndarray  # (n, 3) m, world; NaN before RUNNING
    measured_position: np.ndarray  # (n, 3) m, world; NaN while WAITING
    min_clearance: np.ndarray  # (n,) m, NaN without obstacles or while WAITING
    goal_position_error: np.ndarray  # (n,) m, NaN while WAITING
    goal_orientation_error: np.ndarray  # (n,) rad, NaN while WAITING
    tick_compute_us: np.ndarray  # (n,) us
    period_error_us: np.ndarray  # (n,) us
    overruns: int  # cumulative, last message
    messages_rejected: int  # cumulative, last message


@dataclass
class StatusSeries:
    """IIWA_STATUS over time, n messages in log order, N joints."""

    t: np.ndarray  # (n,) s since the log's first message
    joint_velocity: np.ndarray  # (n, N) rad/s, estimated
    num_contacts: np.ndarray  # (n,) contact pairs in the last step
    contacts_total: int  # cumulative, last message
    watchdog_engaged: np.ndarray  # (n,) bool
    commands_rejected: int  # cumulative, last message
    flange_clearance: np.ndarray  # (n,) m, NaN without obstacles
    arm_clearance: np.ndarray  # (n,) m, NaN without obstacles
    velocity_limits: np.ndarray | None  # (N,) rad/s from the URDF; None when its N differs


@dataclass
class LcmLog:
    """What tools/plot reads from one log."""

    path: Path
    counts: Counter  # channel -> events
    skipped: Counter  # channel -> messages that did not decode (or changed joint count)
    planner: PlannerSeries | None
    status: StatusSeries | None


def open_lcm_log(path: Path) -> lcm.EventLog:
    """The LCM log `path` opened for reading; PlotError when it is missing or cannot be opened."""
    require_file(path, "LCM log")
    try:
        return lcm.EventLog(str(path), "r")
    except OSError as error:
        raise PlotError(f"LCM log {path}: cannot open it: {error.strerror or error}") from error


def read_lcm_log(path: Path, urdf: Path) -> LcmLog:
    """Reads PLANNER_STATE and IIWA_STATUS from the log `path`, the joint speed limits from the
    arm's `urdf`; PlotError when the log holds neither channel or the URDF is unreadable."""
    try:
        velocity_limits = load_arm(urdf).velocity_limits()
    except UrdfError as error:
        raise PlotError(str(error)) from error
    types = lcm_types()
    planner_state_t, iiwa_status_t = types.planner_state_t, types.iiwa_status_t
    counts: Counter = Counter()
    skipped: Counter = Counter()
    planner_messages = []
    status_messages = []
    log = open_lcm_log(path)
    for event in log:
        counts[event.channel] += 1
        if event.channel == "PLANNER_STATE":
            kind, messages = planner_state_t, planner_messages
        elif event.channel == "IIWA_STATUS":
            kind, messages = iiwa_status_t, status_messages
        else:
            continue
        try:
            messages.append(kind.decode(event.data))
        except (ValueError, struct.error):
            skipped[event.channel] += 1
    log.close()
    if not counts:
        raise PlotError(f"LCM log {path}: no events (not an LCM log file?)")
    if not planner_messages and not status_messages:
        channels = ", ".join(f"{channel} {n}" for channel, n in sorted(counts.items()))
        undecodable = "".join(f"; {n} {channel} did not decode" for channel, n in skipped.items())
        raise PlotError(
            f"LCM log {path}: no PLANNER_STATE or IIWA_STATUS messages (events: {channels}"
            f"{undecodable})"
        )
    t0 = min(m[0].utime for m in (planner_messages, status_messages) if m)
    return LcmLog(
        path=path,
        counts=counts,
        skipped=skipped,
        planner=_planner_series(planner_messages, t0) if planner_messages else None,
        status=(_status_series(status_messages, t0, skipped, velocity_limits)
                if status_messages else None),
    )


def _planner_series(messages: list, t0: int) -> PlannerSeries:
    """The messages as arrays; what the planner does not know yet is NaN: everything while
    WAITING (no IIWA_STATUS yet), the desired position while APPROACHING (no DMP yet)."""
    codes = state_codes()
    faults = [m.fault for m in messages if m.state == codes["fault"]]
    state = np.array([m.state for m in messages])

    def known(values: list, first_state: int) -> np.ndarray:
        array = np.array(values, dtype=float)
        array[state < first_state] = np.nan
        return array

    return PlannerSeries(
        t=(np.array([m.utime for m in messages], dtype=np.int64) - t0) * 1e-6,
        state=state,
        first_fault=faults[0] if faults else "",
        desired_position=known([m.desired_position for m in messages], codes["running"]),
        measured_position=known([m.measured_position for m in messages], codes["approaching"]),
        min_clearance=known(clearances([m.min_clearance for m in messages]), codes["approaching"]),
        goal_position_error=known([m.goal_position_error for m in messages], codes["approaching"]),
        goal_orientation_error=known([m.goal_orientation_error for m in messages], codes["approaching"]),
        tick_compute_us=np.array([m.tick_compute_us for m in messages]),
        period_error_us=np.array([m.period_error_us for m in messages]),
        overruns=messages[-1].overruns,
        messages_rejected=messages[-1].messages_rejected,
    )


def _status_series(messages: list, t0: int, skipped: Counter,
                   velocity_limits: np.ndarray) -> StatusSeries:
    joints = messages[0].num_joints
    kept = [m for m in messages if m.num_joints == joints]
    if len(kept) < len(messages):
        skipped["IIWA_STATUS"] += len(messages) - len(kept)
    return StatusSeries(
        t=(np.array([m.utime for m in kept], dtype=np.int64) - t0) * 1e-6,
        joint_velocity=np.array([m.joint_velocity_estimated for m in kept]).reshape(-1, joints),
        num_contacts=np.array([m.num_contacts for m in kept]),
        contacts_total=kept[-1].contacts_total,
        watchdog_engaged=np.array([m.watchdog_engaged for m in kept], dtype=bool),
        commands_rejected=kept[-1].commands_rejected,
        flange_clearance=clearances([m.flange_clearance for m in kept]),
        arm_clearance=clearances([m.arm_clearance for m in kept]),
        velocity_limits=velocity_limits if len(velocity_limits) == joints else None,
    )


def _duration(data: LcmLog) -> float:
    """s from the first to the last PLANNER_STATE or IIWA_STATUS (by utime)."""
    return max(series.t.max() for series in (data.planner, data.status) if series is not None)


def _velocity_ratio(status: StatusSeries) -> np.ndarray | None:
    """(n, N) |qd_i| / limit_i with the URDF's limits, None when its joint count differs."""
    if status.velocity_limits is None:
        return None
    return np.abs(status.joint_velocity) / status.velocity_limits


def _state_colour(state: int) -> str:
    """The shading colour of a planner state (grey for an unknown one)."""
    return _STATE_COLOURS.get(state_name(state), "0.5")


def _state_spans(planner: PlannerSeries) -> list[tuple[int, float, float]]:
    """(state, t_begin, t_end) for each run of equal planner states."""
    changes = np.flatnonzero(np.diff(planner.state)) + 1
    begins = np.concatenate([[0], changes])
    ends = np.concatenate([changes, [len(planner.t) - 1]])
    return [(int(planner.state[b]), planner.t[b], planner.t[e]) for b, e in zip(begins, ends)]


def _tracking_error(planner: PlannerSeries) -> np.ndarray:
    """(n,) |p_desired - p_measured| in m, NaN before the DMP runs."""
    return np.linalg.norm(planner.desired_position - planner.measured_position, axis=1)


def _maximum_text(values: np.ndarray, unit: str) -> str:
    """"2.31 mm" for the largest non-NaN value, "-" when all are NaN."""
    return "-" if np.all(np.isnan(values)) else f"{np.nanmax(values):.3g} {unit}"


def _minimum(t: np.ndarray, values: np.ndarray, unit: str) -> str:
    """"0.210 m at 7.20 s" for the smallest non-NaN value, "no obstacle" when all are NaN."""
    if np.all(np.isnan(values)):
        return "no obstacle"
    k = int(np.nanargmin(values))
    return f"{values[k]:.4f} {unit} at {t[k]:.2f} s"


def summarize(data: LcmLog) -> list[str]:
    """The text summary: duration, states, errors, clearance, joint speeds, contacts, timing."""
    counts = ", ".join(f"{channel} {n}" for channel, n in sorted(data.counts.items()))
    lines = [f"log {data.path}: {sum(data.counts.values())} events ({counts})"]
    if data.skipped:
        lines.append("skipped (undecodable or inconsistent): "
                     + ", ".join(f"{c} {n}" for c, n in sorted(data.skipped.items())))
    lines.append(f"duration: {_duration(data):.3f} s of message time (utime)")
    planner, status = data.planner, data.status
    clearance = []
    if planner is not None:
        starts = ", ".join(f"{state_name(s)} from {b:.3f} s" for s, b, _ in _state_spans(planner))
        lines.append(f"planner states: {starts}")
        if planner.first_fault:
            lines.append(f"planner fault: {planner.first_fault}")
        tracking = _tracking_error(planner)
        lines.append(
            f"goal error at the end: {planner.goal_position_error[-1]:.4g} m, "
            f"{planner.goal_orientation_error[-1]:.4g} rad; max tracking error "
            f"|p_desired - p_measured| {_maximum_text(1e3 * tracking, 'mm')}"
        )
        clearance.append(f"planner flange {_minimum(planner.t, planner.min_clearance, 'm')}")
    if status is not None:
        clearance.append(f"sim flange {_minimum(status.t, status.flange_clearance, 'm')}")
        clearance.append(f"sim arm {_minimum(status.t, status.arm_clearance, 'm')}")
    lines.append("min clearance: " + "; ".join(clearance))
    if status is not None:
        ratio = _velocity_ratio(status)
        if ratio is not None:
            k, joint = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
            lines.append(
                f"max velocity ratio |qd_i|/limit_i: {ratio[k, joint]:.3f} "
                f"(joint {joint + 1} at {status.t[k]:.2f} s)"
            )
        else:
            lines.append(f"max |qd_i|: {np.max(np.abs(status.joint_velocity)):.3f} rad/s "
                         f"({status.joint_velocity.shape[1]} joints: not the URDF's)")
        lines.append(
            f"contacts: {int(np.count_nonzero(status.num_contacts))} statuses with contacts "
            f"(contacts_total {status.contacts_total}); watchdog engaged in "
            f"{int(np.count_nonzero(status.watchdog_engaged))} statuses; commands rejected "
            f"{status.commands_rejected}"
        )
    if planner is not None:
        lines.append(
            f"ticks: compute mean {np.mean(planner.tick_compute_us):.1f} us, max "
            f"{np.max(planner.tick_compute_us):.1f} us; |period error| max "
            f"{np.max(np.abs(planner.period_error_us)):.1f} us; overruns {planner.overruns}; "
            f"messages rejected {planner.messages_rejected}"
        )
    return lines


def plot_lcm_log(data: LcmLog, out: Path) -> None:
    """Writes the five panels (module comment) into the PNG `out`."""
    fig, axes = plt.subplots(5, 1, figsize=(13, 18), sharex=True, layout="constrained")
    planner, status = data.planner, data.status
    _plot_positions(axes[0], planner)
    _plot_errors(axes[1], planner)
    _plot_clearance(axes[2], planner, status)
    _plot_joint_speeds(axes[3], status)
    _plot_timing(axes[4], planner)
    if planner is not None:
        for ax in axes:
            for state, begin, end in _state_spans(planner):
                ax.axvspan(begin, end, color=_state_colour(state), alpha=0.08, lw=0)
        shown = sorted(set(int(s) for s in np.unique(planner.state)))
        fig.legend(
            handles=[Patch(color=_state_colour(s), alpha=0.3, label=f"planner {state_name(s)}")
                     for s in shown],
            loc="outside upper right", ncol=len(shown), fontsize=9,
        )
    axes[-1].set_xlim(0.0, _duration(data))
    axes[-1].set_xlabel("t (s): message utime since the log's first message")
    title = f"LCM log: {data.path.name}"
    if planner is not None and planner.first_fault:
        title += f"  (planner fault: {planner.first_fault})"
    fig.suptitle(title, fontsize=12, x=0.02, ha="left")
    save_png(fig, out)


def _no_data(ax, channel: str, title: str) -> None:
    """A titled panel saying that the log has no messages on `channel`."""
    ax.set_title(title)
    ax.text(0.5, 0.5, f"no {channel} messages in the log", ha="center", va="center",
            transform=ax.transAxes, color="0.4")


def _plot_positions(ax, planner: PlannerSeries | None) -> None:
    title = "Flange position: desired (DMP) vs measured (forward kinematics), world frame"
    if planner is None:
        _no_data(ax, "PLANNER_STATE", title)
        return
    for i, (axis, colour) in enumerate(zip(_AXES, _AXIS_COLOURS)):
        ax.plot(planner.t, planner.desired_position[:, i], "--", color=colour, lw=1.5)
        ax.plot(planner.t, planner.measured_position[:, i], color=colour, lw=1.2, alpha=0.8)
    handles = [Line2D([], [], color=c, lw=2, label=a) for a, c in zip(_AXES, _AXIS_COLOURS)]
    handles += [Line2D([], [], color="black", ls="--", label="desired"),
                Line2D([], [], color="black", label="measured")]
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))
    ax.set_ylabel("position (m)")
    ax.set_title(title)
    ax.grid(alpha=0.3)


def _plot_errors(ax, planner: PlannerSeries | None) -> None:
    title = "Goal errors and tracking error (log scale)"
    if planner is None:
        _no_data(ax, "PLANNER_STATE", title)
        return
    tracking = _tracking_error(planner)
    ax.semilogy(planner.t, planner.goal_position_error, color="tab:blue",
                label="goal position error (m)")
    ax.semilogy(planner.t, planner.goal_orientation_error, color="tab:purple",
                label="goal orientation error (rad)")
    ax.semilogy(planner.t, tracking, color="tab:gray", lw=1,
                label="tracking |p_desired − p_measured| (m)")
    ax.set_ylabel("error (m or rad)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))


def _plot_clearance(ax, planner: PlannerSeries | None, status: StatusSeries | None) -> None:
    ax.set_title("Clearance to the nearest obstacle surface (negative: overlapping)")
    plotted = False
    if planner is not None and not np.all(np.isnan(planner.min_clearance)):
        ax.plot(planner.t, planner.min_clearance, color="tab:blue", lw=2,
                label="planner: flange (PLANNER_STATE.min_clearance)")
        plotted = True
    if status is not None:
        sim = ((status.flange_clearance, "tab:cyan", "sim: flange origin"),
               (status.arm_clearance, "tab:orange", "sim: whole arm (links)"))
        for values, colour, label in sim:
            if not np.all(np.isnan(values)):
                ax.plot(status.t, values, "--", color=colour, lw=1.5, label=label)
                plotted = True
        touching = status.num_contacts > 0
        if np.any(touching):
            ax.plot(status.t[touching], np.zeros(np.count_nonzero(touching)), "|", color="tab:red",
                    ms=12, label="sim: contact in the step")
            plotted = True
    if not plotted:
        ax.text(0.5, 0.5, "no obstacle in the log", ha="center", va="center",
                transform=ax.transAxes, color="0.4")
        return
    ax.axhline(0.0, color="tab:red", lw=1)
    ax.set_ylabel("clearance (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))


def _plot_joint_speeds(ax, status: StatusSeries | None) -> None:
    if status is None:
        _no_data(ax, "IIWA_STATUS", "Joint speeds")
        return
    ratio = _velocity_ratio(status)
    colours = plt.get_cmap("tab10").colors
    if ratio is None:
        ax.set_title("Joint speeds |qd_i| (estimated)")
        for i in range(status.joint_velocity.shape[1]):
            ax.plot(status.t, np.abs(status.joint_velocity[:, i]), color=colours[i % 10],
                    label=f"joint {i + 1}")
        ax.set_ylabel("|qd_i| (rad/s)")
    else:
        ax.set_title("Joint speeds relative to the URDF's limits: |qd_i| / limit_i, qd estimated")
        for i in range(ratio.shape[1]):
            ax.plot(status.t, ratio[:, i], color=colours[i], lw=1.2,
                    label=f"joint {i + 1} (limit {status.velocity_limits[i]:.3f} rad/s)")
        ax.axhline(1.0, color="black", lw=1, ls="--", label="limit")
        ax.set_ylabel("|qd_i| / limit_i")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))


def _plot_timing(ax, planner: PlannerSeries | None) -> None:
    title = "Planner tick: compute time and period error"
    if planner is None:
        _no_data(ax, "PLANNER_STATE", title)
        return
    ax.plot(planner.t, planner.tick_compute_us, color="tab:blue", lw=0.8, label="tick compute time")
    ax.plot(planner.t, planner.period_error_us, color="tab:orange", lw=0.8,
            label="period error (actual − nominal)")
    if len(planner.t) > 1:
        title += f" (median tick spacing {1e6 * float(np.median(np.diff(planner.t))):.0f} us)"
    ax.set_ylabel("time (us)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.005, 1.0))
