# SPDX-License-Identifier: BSD-3-Clause
dmpfield_add_test(demo tests/demo/test_demo.cpp RELEASE_ONLY LIBS dmpfield)
