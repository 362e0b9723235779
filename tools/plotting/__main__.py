# SPDX-License-Identifier: BSD-3-Clause
"""Entry point of `python -m plotting` (what tools/plot runs)."""

import sys

from plotting.cli import main

sys.exit(main(sys.argv[1:]))
