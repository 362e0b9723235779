# SPDX-License-Identifier: BSD-3-Clause
dmpfield_add_test(basis tests/dmp/test_basis.cpp RELEASE_ONLY LIBS dmpfield)
dmpfield_add_test(discrete_dmp tests/dmp/test_discrete_dmp.cpp RELEASE_ONLY LIBS dmpfield)
dmpfield_add_test(quaternion_dmp tests/dmp/test_quaternion_dmp.cpp RELEASE_ONLY LIBS dmpfield)
dmpfield_add_test(dmp_allocation tests/dmp/test_allocation.cpp RELEASE_ONLY LIBS dmpfield)
if(TARGET dmpfield_config)
  dmpfield_add_test(dmp_fit_reference tests/dmp/test_fit_reference.cpp RELEASE_ONLY LIBS dmpfield dmpfield::config)
endif()
dmpfield_add_test(dmp_rollout_reference tests/dmp/test_rollout_reference.cpp RELEASE_ONLY LIBS dmpfield)
