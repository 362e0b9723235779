# SPDX-License-Identifier: BSD-3-Clause
"""pytest's settings for the tests of the Python tools (tests/plot/, tests/view/; their ctests
run pytest with --rootdir tests/, so this file applies to them and not to tests/python/).

A session in which every test was skipped exits 77, ctest's SKIP_RETURN_CODE of these tests, so
that ctest reports them skipped (with pytest's reason in the output) and not passed.
"""

import pytest

SKIPPED = 77


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    reporter = session.config.pluginmanager.get_plugin("terminalreporter")
    if reporter is None or exitstatus != pytest.ExitCode.OK:
        return
    stats = reporter.stats
    ran = sum(len(stats.get(key, [])) for key in ("passed", "failed", "error", "xpassed"))
    if ran == 0 and stats.get("skipped"):
        session.exitstatus = SKIPPED
