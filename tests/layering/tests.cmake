# SPDX-License-Identifier: BSD-3-Clause
# The layering rule of include/ and src/: every #include line against src/layers.txt (README,
# "Layout"). Needs no library: it reads the sources.
dmpfield_add_test(layering tests/layering/layering_test.cpp RELEASE_ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/layers.txt)
