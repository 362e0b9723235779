# SPDX-License-Identifier: BSD-3-Clause
import sys

from dmpfield_tools.view.cli import main

sys.exit(main())
