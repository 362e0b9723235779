# SPDX-License-Identifier: BSD-3-Clause
"""The tools' input error."""


class ToolError(Exception):
    """Bad input (a missing or malformed file, no build): the tool prints it on one line and
    exits 2."""
