# SPDX-License-Identifier: BSD-3-Clause
"""Plots of the project's outputs: dmp-rollout CSVs and LCM logs of the running system.

Run through tools/plot; `tools/plot --help` documents the command line.
"""
