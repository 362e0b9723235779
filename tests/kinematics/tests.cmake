# SPDX-License-Identifier: BSD-3-Clause
# Kinematics: the iiwa URDF, FK, Jacobians, damped pseudo-inverse, IK and the iiwa-kin CLI.
if(TARGET dmpfield_kinematics)
  dmpfield_add_test(kinematics tests/kinematics/kinematics_test.cpp RELEASE_ONLY
                    SOURCES tests/kinematics/kinematics_ik_test.cpp LIBS dmpfield_kinematics)
  dmpfield_add_test(kinematics_alloc tests/kinematics/allocation_test.cpp RELEASE_ONLY LIBS dmpfield_kinematics)
  dmpfield_add_test(link_capsule tests/kinematics/link_capsule_test.cpp RELEASE_ONLY LIBS dmpfield_kinematics)
  if(TARGET iiwa-kin)
    dmpfield_add_test(kinematics_cli tests/kinematics/iiwa_kin_cli_test.cpp LIBS dmpfield_kinematics)
    add_dependencies(test_kinematics_cli iiwa-kin)
  endif()
endif()
