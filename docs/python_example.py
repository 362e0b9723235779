#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""dmpfield from Python: learn a 2-D DMP from a NumPy demonstration, avoid two obstacles with two
coupling methods (Park 2008's dynamic potential field and Hoffmann 2009's steering angle), and
plot both with matplotlib (docs/python.md, "Example").

    python docs/python_example.py [OUT.png]      (default docs/python_example.png)
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import dmpfield as dm  # noqa: E402

# The demonstration: 2 s of a curve from (0, 0) to (1, 0.6), sampled at 1 kHz (m, s).
t = np.linspace(0.0, 2.0, 2001)
s = 0.5 - 0.5 * np.cos(np.pi * t / 2.0)  # 0 -> 1, at rest at both ends
y = np.stack([s, 0.6 * s + 0.25 * np.sin(np.pi * s)], axis=1)  # (T, 2)
dmp = dm.DiscreteDmp(dm.DmpParameters(alpha_z=50.0, n_basis=100), t, y)

# Two spheres on the demonstrated path, the same two for each method.
centres = [(0.35, 0.42), (0.72, 0.62)]
radius = 0.05
methods = {
    "dynamic potential (Park 2008)": dict(field=dm.FieldType.dynamic, lambda_=1.0, beta=2.0),
    "steering angle (Hoffmann 2009)": dict(field=dm.FieldType.steering, gamma=4000.0),
}

free = dm.DiscreteDmpRollout(dmp).run(0.001, 2500)
fig, ax = plt.subplots(figsize=(7, 5))
ax.plot(y[:, 0], y[:, 1], "k:", label="demonstration")
ax.plot(free["y"][:, 0], free["y"][:, 1], color="0.6", label="rollout, no obstacles")
for (name, field), colour in zip(methods.items(), ("tab:blue", "tab:orange")):
    obstacles = [dm.Obstacle(c, radius=radius, **field) for c in centres]
    monitor = dm.ProgressMonitor(dm.ProgressSettings(0.01, 0.2, 0.01), 2)
    out = dm.DiscreteDmpRollout(dmp).run(0.001, 2500, obstacles, monitor)
    clearance = min(dm.min_surface_distance(obstacles, p) for p in out["y"])
    report = monitor.report()
    ax.plot(
        out["y"][:, 0],
        out["y"][:, 1],
        color=colour,
        label=f"{name}: {report.outcome.name}, clearance {clearance * 100:.1f} cm",
    )
for c in centres:
    ax.add_patch(plt.Circle(c, radius, color="tab:red", alpha=0.4))
ax.plot(*y[-1], "k*", markersize=10, label="goal")
ax.set_aspect("equal")
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m)")
ax.set_title("dmpfield from Python: two obstacles, two coupling methods")
ax.legend(loc="lower right", fontsize=8)
out_path = (
    Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("python_example.png")
)
fig.savefig(out_path, dpi=110, bbox_inches="tight")
print(f"wrote {out_path}")
