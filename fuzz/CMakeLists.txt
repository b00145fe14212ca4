# libFuzzer targets for the scene and campaign parsers (docs/stability.md). Needs clang:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DRUBBLE_FUZZ=ON -DRUBBLE_BUILD_TESTS=OFF \
#     -DRUBBLE_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build-fuzz --target fuzz_scene fuzz_campaign -j2
#   build-fuzz/fuzz/fuzz_scene -max_total_time=30 -max_len=4096 fuzz/corpus/scene
# The parser sources are compiled here, instrumented, rather than linked from the uninstrumented libraries,
# so the fuzzer sees their branches.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RUBBLE_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++ cmake ...")
endif()
set(RUBBLE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)

add_library(rubble_fuzz_parsers STATIC ${CMAKE_SOURCE_DIR}/solver/scene/scene_values.cpp
  ${CMAKE_SOURCE_DIR}/solver/scene/scene_keys.cpp ${CMAKE_SOURCE_DIR}/solver/scene/scene_validate.cpp
  ${CMAKE_SOURCE_DIR}/solver/scene/scene_physics.cpp
  ${CMAKE_SOURCE_DIR}/sweep/campaign.cpp ${CMAKE_SOURCE_DIR}/solver/core/version.cpp)
target_include_directories(rubble_fuzz_parsers PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(rubble_fuzz_parsers PRIVATE RUBBLE_GIT_VERSION="${RUBBLE_GIT_VERSION}")
target_compile_options(rubble_fuzz_parsers PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
target_link_libraries(rubble_fuzz_parsers PUBLIC yaml-cpp Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
  PkgConfig::XXHASH)

foreach(target fuzz_scene fuzz_campaign)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE ${RUBBLE_FUZZ_FLAGS})
  target_link_options(${target} PRIVATE ${RUBBLE_FUZZ_FLAGS})
  target_link_libraries(${target} PRIVATE rubble_fuzz_parsers)
endforeach()
