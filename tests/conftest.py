# SPDX-License-Identifier: BSD-3-Clause
"""pytest's settings for every pytest run under tests/ (the repository's pyproject.toml makes
the root pytest's rootdir, so pytest loads this file for tests/plot/, tests/view/, tests/python/).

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
