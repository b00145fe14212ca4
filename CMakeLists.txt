cmake_minimum_required(VERSION 3.20)
# C is enabled because CMake's FindHDF5 needs it.
project(rubble VERSION 0.1.0 LANGUAGES CXX C)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Off by default: the hot kernels dispatch to the CPU's best SIMD at run time (solver/core/simd_target.hpp), so one
# binary runs at full speed on every x86-64 node. -march=native binaries die on older CPUs (illegal instruction).
option(RUBBLE_NATIVE "Tune all code for the build machine (-march=native): not portable" OFF)
option(RUBBLE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RUBBLE_BUILD_BENCHMARKS "Build the Google Benchmark kernels" ON)
option(RUBBLE_FUZZ "Build the libFuzzer parser targets (clang only; fuzz/CMakeLists.txt)" OFF)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(hwy REQUIRED) # Google Highway: portable SIMD with run-time dispatch
find_package(Boost 1.71 REQUIRED) # header-only: Boost.Math's Student t (solver/core/stats.hpp)
find_package(MPI COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)

# Warnings are errors-in-spirit: the tree is kept at zero with these flags.
add_compile_options(-Wall -Wextra -Wpedantic)
# -fno-math-errno lets g++ vectorise 1/sqrt (measured 8x on direct gravity here); no -ffast-math, so
# results stay IEEE and reproducible.
add_compile_options($<$<CONFIG:Release>:-fno-math-errno>)
if(RUBBLE_NATIVE)
  add_compile_options(-march=native)
  # A native AVX-512 VNNI/VBMI2 baseline is Highway's AVX3_DL target, which it builds only when asked.
  add_compile_definitions(HWY_WANT_AVX3_DL)
endif()

# The code version recorded in every result (git describe, with a dirty flag): RUBBLE_GIT_VERSION.
include(cmake/git_version.cmake)

# The Python interpreter for plots, the reader package and its tests: Debian's (python3-matplotlib,
# python3-h5py, python3-pandas install for it), not whichever python3 is first on PATH.
if(DEFINED ENV{RUBBLE_PYTHON} AND NOT "$ENV{RUBBLE_PYTHON}" STREQUAL "")
  set(RUBBLE_PYTHON_DEFAULT "$ENV{RUBBLE_PYTHON}")
else()
  set(RUBBLE_PYTHON_DEFAULT /usr/bin/python3)
endif()
set(RUBBLE_PYTHON "${RUBBLE_PYTHON_DEFAULT}" CACHE FILEPATH "Python used by the tests of python/ (the program reads $RUBBLE_PYTHON at run time)")

add_subdirectory(solver)
add_subdirectory(sweep)
add_subdirectory(analysis)
add_subdirectory(cli)

if(RUBBLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RUBBLE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(RUBBLE_FUZZ)
  add_subdirectory(fuzz)
endif()

# `cmake --install`: the program (cli/), the plot scripts (analysis/), and here the campaigns and scenes, the
# docs and the Python reader, so an installed rubble carries what it needs (docs/install in README.md).
install(DIRECTORY campaigns/ DESTINATION share/rubble/campaigns)
install(DIRECTORY docs/ DESTINATION share/rubble/docs)
install(FILES README.md LICENSE CITATION.cff DESTINATION share/rubble)
install(DIRECTORY python/rubble DESTINATION share/rubble/python PATTERN "__pycache__" EXCLUDE)
install(FILES python/pyproject.toml DESTINATION share/rubble/python)
# The package also goes where the interpreter looks under this prefix (Debian: lib/python3.X/dist-packages).
execute_process(COMMAND ${RUBBLE_PYTHON} -c
  "import sys, sysconfig; print('lib/python%d.%d/%s' % (sys.version_info[0], sys.version_info[1], 'dist-packages' if 'deb_system' in sysconfig.get_scheme_names() else 'site-packages'))"
  OUTPUT_VARIABLE RUBBLE_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RUBBLE_PYTHON_SITE)
  set(RUBBLE_PYTHON_SITE lib/python3/dist-packages)
endif()
set(RUBBLE_PYTHON_INSTALL_DIR "${RUBBLE_PYTHON_SITE}" CACHE STRING "Where cmake --install puts the rubble package, relative to the prefix")
install(DIRECTORY python/rubble DESTINATION ${RUBBLE_PYTHON_INSTALL_DIR} PATTERN "__pycache__" EXCLUDE)
