# SPDX-License-Identifier: BSD-3-Clause
"""The project's Python tools (tools/launch, ...), one package."""
