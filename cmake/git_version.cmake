# Writes the code-version header at build time, so that a commit made after CMake configured the build is
# still what results record: git describe (with a dirty flag) into OUT from the template IN. configure_file
# rewrites OUT only when the text changes, so an unchanged version recompiles nothing.
# Run as: cmake -DSRC=<source dir> -DIN=<template> -DOUT=<header> -P git_version.cmake
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${SRC} OUTPUT_VARIABLE RUBBLE_GIT_VERSION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RUBBLE_GIT_VERSION)
  set(RUBBLE_GIT_VERSION "unknown")
endif()
configure_file(${IN} ${OUT} @ONLY)
