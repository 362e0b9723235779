# SPDX-License-Identifier: BSD-3-Clause
# Potential-field coupling terms (report chapter 3).
dmpfield_add_test(obstacle_field tests/coupling/obstacle_field_test.cpp RELEASE_ONLY
                  SOURCES tests/coupling/obstacle_field_limits_test.cpp
                          tests/coupling/field_support.cpp LIBS dmpfield)
# The obstacle set the planner and the simulator share.
dmpfield_add_test(obstacle_set tests/coupling/obstacle_set_test.cpp LIBS dmpfield)
# The steering and volumetric fields and the outcome of a rollout (issue 17).
dmpfield_add_test(coupling_methods tests/coupling/coupling_methods_test.cpp RELEASE_ONLY
                  SOURCES tests/coupling/field_support.cpp LIBS dmpfield)
# Obstacles of real shape: distances and normals of spheres, boxes, capsules, planes (issue 18).
dmpfield_add_test(shapes tests/coupling/shapes_test.cpp RELEASE_ONLY LIBS dmpfield)
# Every coupling method on the surface of a box, capsule or plane (issue 18).
dmpfield_add_test(coupling_shapes tests/coupling/coupling_shapes_test.cpp RELEASE_ONLY LIBS dmpfield)
