# SPDX-License-Identifier: BSD-3-Clause
"""Entry point of `python -m dmpfield_tools.plot` (what tools/plot runs)."""

import sys

from dmpfield_tools.plot.cli import main

sys.exit(main(sys.argv[1:]))
