# SPDX-License-Identifier: BSD-3-Clause
# Run after a test binary is linked (cmake -DEXE=binary -DREGISTERED=a,b,c -P check_cases.cmake):
# fails the build when the binary holds a case that dmpfield_add_test did not register with ctest,
# since such a case would never run. The other way round, a registered case that the binary does
# not hold fails in ctest (the binary refuses a name it does not know).
cmake_minimum_required(VERSION 3.22)
execute_process(COMMAND ${EXE} --list OUTPUT_VARIABLE listed RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "${EXE} --list failed (${result})")
endif()
string(REGEX REPLACE "\n$" "" listed "${listed}")
string(REPLACE "\n" ";" listed "${listed}")
string(REPLACE "," ";" registered "${REGISTERED}")
foreach(case IN LISTS listed)
  if(NOT case IN_LIST registered)
    message(FATAL_ERROR "${EXE} holds the case ${case}, which no cmocka_unit_test(${case}) in its "
                        "source registers with ctest")
  endif()
endforeach()
