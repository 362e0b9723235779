# SPDX-License-Identifier: BSD-3-Clause
import sys

from viewer.cli import main

sys.exit(main())
