# SPDX-License-Identifier: BSD-3-Clause
"""What the Python tools (tools/plot, tools/view, tools/drake-sim) share: the arm read from its
URDF (arm.py), the LCM message types generated at build time with the planner's state names and
the "no obstacle" clearance (messages.py), and the tools' input error (errors.py).

Each fact has one source: joint limits and shapes come from the URDF, state codes and names from
lcmtypes/planner_state_t.lcm through lcm-gen's classes."""
