# SPDX-License-Identifier: BSD-3-Clause
"""tools/view: the arm, its obstacles and paths in 3-D with meshcat, live or from LCM logs."""
