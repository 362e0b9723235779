# SPDX-License-Identifier: BSD-3-Clause
# The simulator core alone (src/sim/, dmpfield_arm_sim: ODE, no LCM): the model, the bounded
# physics, the obstacles and contacts, the ODE failure path.
if(TARGET dmpfield_arm_sim)
  dmpfield_add_test(sim_core tests/sim/arm_simulator_test.cpp
                    SOURCES tests/sim/arm_simulator_contacts_test.cpp LIBS dmpfield::arm_sim)
endif()
