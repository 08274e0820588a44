# Fuzz targets. With SOLIDRAY_FUZZ=ON (a clang build made by `tools/dev fuzz`) each links libFuzzer;
# in ordinary builds each gets a replay main instead, and CTest replays the inputs kept in
# tests/data/fuzz/<target>/ (every input that ever broke something) through it.
set(SOLIDRAY_FUZZ_TARGETS lexer scene expression png ini)
foreach(target ${SOLIDRAY_FUZZ_TARGETS})
  if(SOLIDRAY_FUZZ)
    add_executable(fuzz_${target} ${target}_fuzz.cpp)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${target} ${target}_fuzz.cpp replay_main.cpp)
  endif()
  target_link_libraries(fuzz_${target} PRIVATE solidray_render)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  if(BUILD_TESTING AND NOT SOLIDRAY_FUZZ)
    # Inputs may #include or #fopen relative names: replay them in an empty folder.
    file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz/replay-${target})
    add_test(NAME fuzz.replay.${target} COMMAND fuzz_${target} ${CMAKE_SOURCE_DIR}/tests/data/fuzz/${target})
    set_tests_properties(fuzz.replay.${target} PROPERTIES LABELS unit TIMEOUT 120
                         WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz/replay-${target})
  endif()
endforeach()
