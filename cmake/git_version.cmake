# The code version recorded in every result: git describe (with a dirty flag) of RUBBLE_GIT_DIR into
# RUBBLE_GIT_VERSION ("unknown" outside a git checkout).
# - Included by CMakeLists.txt at configure time (RUBBLE_GIT_DIR defaults to the source tree).
# - Run at every build (solver/CMakeLists.txt) as
#     cmake -DRUBBLE_GIT_DIR=<source dir> -DIN=<template> -DOUT=<header> -P git_version.cmake
#   so that a commit made after configuring is what results record. configure_file rewrites OUT only when
#   the text changes, so an unchanged version recompiles nothing.
if(NOT DEFINED RUBBLE_GIT_DIR)
  set(RUBBLE_GIT_DIR ${CMAKE_SOURCE_DIR})
endif()
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${RUBBLE_GIT_DIR} OUTPUT_VARIABLE RUBBLE_GIT_VERSION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DEFINED RUBBLE_RELEASE_VERSION)
  set(RUBBLE_RELEASE_VERSION ${PROJECT_VERSION}) # at configure time: project(VERSION)
endif()
if(NOT RUBBLE_GIT_VERSION)
  set(RUBBLE_GIT_VERSION "unknown")
endif()
if(DEFINED OUT)
  configure_file(${IN} ${OUT} @ONLY)
endif()
