# SPDX-License-Identifier: BSD-3-Clause
"""Plots the report of dmp-scenarios --json (issue 17) into a PNG.

    tools/plot-scenarios REPORT [--out PNG] [--markdown]

REPORT is the output of `dmp-scenarios --json` (the JSON is its last line; the table before it
is skipped), or - for stdin. Without a sweep: the success rate per method and family (bars) and
the exact head-on case's paths for every method (the demonstration dashed, the obstacle a grey
disc, as the report's figures draw them). With --sweep: success rate and median minimum
clearance against the swept value, one line per family and method. Needs matplotlib (the
project's .venv, through the launcher tools/plot-scenarios). --markdown prints the report's
table as Markdown (docs/results.md) instead. Exit codes: 0 done, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from types import ModuleType
from typing import TYPE_CHECKING, Any, NoReturn

from dmpfield_tools import REPO_ROOT

if TYPE_CHECKING:
    from matplotlib.figure import Figure

Report = dict[str, Any]  # the JSON object dmp-scenarios --json prints

COLOURS = {
    "static": "tab:blue",
    "dynamic": "tab:orange",
    "steering": "tab:green",
    "volumetric": "tab:red",
    "modulation": "tab:purple",
}


def fail(message: str) -> NoReturn:
    print(f"plot-scenarios: {message}", file=sys.stderr)
    sys.exit(2)


def load(path: str) -> Report:
    try:
        text = sys.stdin.read() if path == "-" else open(path, encoding="utf-8").read()
    except OSError as error:
        fail(f"{path}: {error.strerror}")
    lines = [line for line in text.splitlines() if line.startswith("{")]
    if not lines:
        fail(f"{path}: no JSON line (expected the output of dmp-scenarios --json)")
    try:
        report = json.loads(lines[-1])
    except json.JSONDecodeError as error:
        fail(f"{path}: the JSON line does not parse: {error}")
    if report.get("program") != "dmp-scenarios" or "runs" not in report:
        fail(f"{path}: not a dmp-scenarios report (no 'program': 'dmp-scenarios', 'runs')")
    return report


def plot_report(report: Report, plt: ModuleType) -> Figure:
    run = report["runs"][0]
    families = [f["family"] for f in run["families"]]
    methods = [m["method"] for m in run["families"][0]["methods"]] if families else []
    head_on = report.get("head_on")
    columns = 2 if head_on else 1
    fig, axes = plt.subplots(1, columns, figsize=(7 * columns, 5.4), squeeze=False)
    ax = axes[0][0]
    width = 0.8 / max(len(methods), 1)
    for k, method in enumerate(methods):
        rates = []
        for family in run["families"]:
            cell = next(m for m in family["methods"] if m["method"] == method)
            rates.append(cell["success_rate"] if cell["success_rate"] is not None else 0.0)
        xs = [i + (k - (len(methods) - 1) / 2) * width for i in range(len(families))]
        ax.bar(xs, rates, width, label=method, color=COLOURS.get(method))
    labels = [f"{f['family']}\n({f['generated'] - f['excluded']})" for f in run["families"]]
    ax.set_xticks(range(len(families)), labels)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate")
    ax.set_title(f"dmp-scenarios: success per family (scenarios run), seed {report['seed']}")
    ax.axhline(0.99, color="grey", linewidth=0.6, linestyle=":")
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=5)
    if head_on:
        ax = axes[0][1]
        demo = head_on["demo"]
        ax.plot(demo[0::2], demo[1::2], "k--", linewidth=1.2, label="demonstration")
        for method, path in head_on["paths"].items():
            xy = path["xy"]
            ax.plot(
                xy[0::2],
                xy[1::2],
                color=COLOURS.get(method),
                linewidth=1.4,
                label=f"{method}: {path['outcome']}",
            )
        circle = plt.Circle(head_on["obstacle"], head_on["radius"], color="0.6", alpha=0.7)
        ax.add_patch(circle)
        ax.plot(*head_on["obstacle"], "k+")
        ax.plot(demo[0], demo[1], "ko", markersize=4)
        ax.plot(demo[-2], demo[-1], "kx", markersize=6)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title("head-on case (family one, scenario 0), 2 tau")
        ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.25), ncol=3)
    fig.tight_layout()
    return fig


def _series(report: Report, family: str, method: str, name: str) -> list[float]:
    """The value `name` of (family, method) in each run of a sweep, NaN where it is null."""
    out = []
    for run in report["runs"]:
        fam = next(f for f in run["families"] if f["family"] == family)
        c = next(m for m in fam["methods"] if m["method"] == method)
        out.append(c[name] if c[name] is not None else float("nan"))
    return out


def plot_sweep(report: Report, plt: ModuleType) -> Figure:
    key = report["sweep_key"]
    values = [run["sweep_value"] for run in report["runs"]]
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    first = report["runs"][0]
    styles = ["-", "--", ":", "-.", (0, (5, 1)), (0, (1, 3))]
    for f_index, family in enumerate(first["families"]):
        for cell in family["methods"]:
            method = cell["method"]

            style = styles[f_index % len(styles)]
            one_method = len(family["methods"]) == 1
            colour = f"C{f_index}" if one_method else COLOURS.get(method)
            label = f"{family['family']} {method}"
            axes[0].plot(
                values,
                _series(report, family["family"], method, "success_rate"),
                marker="o",
                linestyle=style,
                color=colour,
                label=label,
            )
            axes[1].plot(
                values,
                _series(report, family["family"], method, "min_clearance_median"),
                marker="o",
                linestyle=style,
                color=colour,
                label=label,
            )
    for ax, name in zip(axes, ["success rate", "median minimum clearance (m)"], strict=False):
        ax.set_xscale("log" if min(values) > 0 and max(values) / min(values) >= 10 else "linear")
        ax.set_xlabel(key)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    axes[0].set_ylim(0, 1.05)
    axes[0].legend(fontsize=7)
    fig.suptitle(
        f"dmp-scenarios --sweep {key}: seed {report['seed']}, {report['count']} per family"
    )
    fig.tight_layout()
    return fig


def markdown(report: Report) -> str:
    def cell(value: float | None, digits: int) -> str:
        return "–" if value is None else f"{value:.{digits}f}"

    lines = []
    for run in report["runs"]:
        if report.get("sweep_key"):
            lines.append(f"\n{report['sweep_key']} = {run['sweep_value']:g}\n")
        lines.append(
            "| family | method | runs | success | collided | stalled | timeout | error | "
            "clearance median (m) | clearance p5 (m) | path / demo | max accel (m/s²) "
            "| µs / rollout |"
        )
        lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for family in run["families"]:
            for c in family["methods"]:
                lines.append(
                    f"| {family['family']} | {c['method']} | {c['runs']} | "
                    f"{cell(c['success_rate'], 3)} | {cell(c['collision_rate'], 3)} | "
                    f"{cell(c['stall_rate'], 3)} | {cell(c['timeout_rate'], 3)} | "
                    f"{cell(c['error_rate'], 3)} | "
                    f"{cell(c['min_clearance_median'], 3)} | {cell(c['min_clearance_p5'], 3)} | "
                    f"{cell(c['path_ratio_median'], 2)} | {cell(c['max_acceleration_max'], 0)} | "
                    f"{cell(c.get('time_per_rollout_us'), 0)} |"
                )
    for family in report["runs"][0]["families"]:
        reasons = family.get("excluded_by")
        why = (
            ", ".join(f"{n} {reason}" for reason, n in reasons.items() if n)
            if reasons
            else "start or goal inside an obstacle"
        )
        lines.append(
            f"\n{family['family']}: {family['generated']} generated, "
            f"{family['excluded']} left out ({why or 'none'})"
        )
    return "\n".join(lines)


def main() -> None:
    if sys.argv[1:] == ["--version"]:
        root = str(REPO_ROOT)
        sys.exit(subprocess.call([os.path.join(root, "tools", "version"), "tools/plot-scenarios"]))
    parser = argparse.ArgumentParser(prog="plot-scenarios", description=__doc__.split("\n")[0])
    parser.add_argument("report", help="dmp-scenarios --json output, - for stdin")
    parser.add_argument("--out", default="scenarios.png", help="the PNG (default scenarios.png)")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    args = parser.parse_args()
    report = load(args.report)
    if args.markdown:
        print(markdown(report))
        return
    os.environ.setdefault("MPLBACKEND", "Agg")
    import matplotlib.pyplot as plt

    fig = plot_sweep(report, plt) if report.get("sweep_key") else plot_report(report, plt)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
