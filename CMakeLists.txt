# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.22)
project(dmpfield VERSION 0.14.0 LANGUAGES C CXX)
# The version, here only: CMake writes it into dmpfield/version.hpp (every program's --version),
# tools/version reads it from this line for the tools/ scripts, CHANGELOG.md names it.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(DMPFIELD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DMPFIELD_BUILD_NODES "Build the LCM processes (needs LCM, ODE, urdfdom)" ON)
option(DMPFIELD_FUZZ "Build the libFuzzer targets (clang; tools/fuzz)" OFF)
# The Python module dmpfield (src/python/, nanobind): built when nanobind is found (tools/setup
# passes nanobind_DIR from .venv); not in the sanitizer build. DMPFIELD_PYTHON_ONLY is what
# `pip install .` builds (pyproject.toml): the library and the module alone, no tests, no nodes,
# kinematics only with urdfdom and configuration files only with yaml-cpp.
option(DMPFIELD_PYTHON "Build the Python module (needs nanobind)" ON)
option(DMPFIELD_PYTHON_ONLY "Build only the library and the Python module (pip install .)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
if(DMPFIELD_PYTHON_ONLY)
  set(DMPFIELD_BUILD_NODES OFF)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the libraries go into the shared module
  find_package(yaml-cpp QUIET)
else()
  find_package(yaml-cpp REQUIRED)
endif()

# Warnings as errors on the project's own code only (interface target linked privately).
add_library(dmpfield_warnings INTERFACE)
target_compile_options(dmpfield_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)

if(DMPFIELD_FUZZ)
  # Coverage instrumentation and ASan + UBSan on everything; the fuzz targets link libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DMPFIELD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/dmpfield/version.hpp @ONLY)
# The generated header alone, for programs that link no project library (dmp-logger); the core
# library dmpfield carries the same include directory.
add_library(dmpfield_version INTERFACE)
target_include_directories(dmpfield_version INTERFACE ${PROJECT_BINARY_DIR}/generated)

# src/nodes/CMakeLists.txt adds lcmtypes/ with the LCM processes (DMPFIELD_BUILD_NODES).
add_subdirectory(src)
if(DMPFIELD_PYTHON AND NOT DMPFIELD_SANITIZE AND NOT DMPFIELD_FUZZ)
  add_subdirectory(src/python)
endif()
if(DMPFIELD_PYTHON_ONLY)
  return()
endif()

enable_testing()
add_subdirectory(tests)

# Installation: the core library (Eigen only) with its headers and a CMake package, so that
# another project can find_package(dmpfield) and link dmpfield::dmpfield; the processes.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS dmpfield dmpfield_warnings EXPORT dmpfieldTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/dmpfield/dmp include/dmpfield/demo include/dmpfield/coupling
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dmpfield)
install(FILES include/dmpfield/EQUATIONS.md ${PROJECT_BINARY_DIR}/generated/dmpfield/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dmpfield)
install(EXPORT dmpfieldTargets NAMESPACE dmpfield::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dmpfield)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/dmpfieldConfig.cmake
     "include(CMakeFindDependencyMacro)\nfind_dependency(Eigen3 3.4 NO_MODULE)\n"
     "include(\${CMAKE_CURRENT_LIST_DIR}/dmpfieldTargets.cmake)\n")
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dmpfieldConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dmpfieldConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/dmpfieldConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dmpfield)
foreach(program iiwa-sim dmp-planner dmp-monitor dmp-rollout dmp-scenarios obstacle-send goal-send iiwa-kin
        dmp-logger dmp-learn)
  if(TARGET ${program})
    if(TARGET lcm)  # installed programs find LCM's shared library where it was linked (.venv)
      set_target_properties(${program} PROPERTIES INSTALL_RPATH "$<TARGET_FILE_DIR:lcm>")
    endif()
    install(TARGETS ${program} RUNTIME DESTINATION bin)
  endif()
endforeach()
# Their data folder (include/dmpfield/config/data_dir.hpp: <prefix>/bin/../share/dmpfield): the
# configurations of config/, with sim.yaml and robots/iiwa14.urdf.
install(DIRECTORY config/ DESTINATION share/dmpfield)
install(FILES LICENSE DESTINATION share/doc/dmpfield)
