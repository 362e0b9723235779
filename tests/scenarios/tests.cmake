# SPDX-License-Identifier: BSD-3-Clause
# The smoke test of the scenario benchmark dmp-scenarios (issue 17): small counts, the report's
# structure and determinism, never its scores.
if(TARGET dmpfield_scenarios)
  dmpfield_add_test(scenarios tests/scenarios/scenarios_test.cpp RELEASE_ONLY LIBS dmpfield_scenarios)
endif()
