# libFuzzer targets, one per parser (README.md, "Fuzzing"). Built by the `fuzz` preset with
# clang: the engine is compiled with -fsanitize=fuzzer-no-link,address,undefined (coverage
# and sanitizers on project code; PCL, OpenCV, SQLite and Qt stay gcc-built and
# uninstrumented), and each target links libFuzzer's main with -fsanitize=fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PERSONA_BUILD_FUZZERS needs clang (use the `fuzz` preset)")
endif()

# persona_add_fuzzer(<name> LIBS ...): executable fuzz_<name> in bin/.
set(PERSONA_FUZZERS)
function(persona_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  persona_warnings(fuzz_${name})
  set(PERSONA_FUZZERS ${PERSONA_FUZZERS} fuzz_${name} PARENT_SCOPE)
endfunction()

persona_add_fuzzer(bnt LIBS persona_scan)
persona_add_fuzzer(lm LIBS persona_scan)
persona_add_fuzzer(pts LIBS persona_core)
persona_add_fuzzer(track LIBS persona_track)
persona_add_fuzzer(openface LIBS persona_track)
persona_add_fuzzer(mediapipe LIBS persona_track)
persona_add_fuzzer(faceapi LIBS persona_track)
persona_add_fuzzer(model LIBS persona_learn)
persona_add_fuzzer(prep_result LIBS persona_prep)
persona_add_fuzzer(workspace LIBS persona_workspace)
persona_add_fuzzer(gltf_avatar LIBS persona_avatar)
persona_add_fuzzer(calibration LIBS persona_track)

# Writes the seeds that `persona` cannot write small enough (a workspace, cropped .bnt).
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE persona_workspace persona_learn persona_track)
persona_warnings(fuzz_make_seeds)

# `cmake --build --preset fuzz` builds this: the targets and the engine layers they use.
add_custom_target(fuzzers ALL)
add_dependencies(fuzzers ${PERSONA_FUZZERS} fuzz_make_seeds)
