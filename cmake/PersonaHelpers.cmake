# Helpers shared by every part of the project.

# Warnings as errors on project code only; third-party headers come in as SYSTEM.
function(persona_warnings target)
  # GCC 12 at -O3 reports false positives inside libstdc++ strings (bug 105651) and
  # Eigen's vectorised copies (stringop-overread, array-bounds, maybe-uninitialized).
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror
                         -Wno-error=deprecated-declarations -Wno-restrict -Wno-stringop-overread
                         -Wno-stringop-overflow -Wno-array-bounds -Wno-maybe-uninitialized)
endfunction()

# persona_add_engine_library(<layer> SOURCES ... [DEPENDS layers...] [PRIVATE_LIBS ...] [PUBLIC_LIBS ...])
# Creates static library persona_<layer>, alias persona::<layer>. DEPENDS names lower layers.
function(persona_add_engine_library layer)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS;PRIVATE_LIBS;PUBLIC_LIBS" ${ARGN})
  set(target persona_${layer})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(persona::${layer} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/engine/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/engine/include>)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)
  foreach(dep IN LISTS ARG_DEPENDS)
    target_link_libraries(${target} PUBLIC persona_${dep})
  endforeach()
  target_link_libraries(${target} PUBLIC Eigen3::Eigen ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  persona_warnings(${target})
endfunction()

# persona_add_test(<name> SOURCES ... LIBS ... LABELS ... [TIMEOUT s] [XVFB])
# A QtTest executable registered with CTest. XVFB runs it under xvfb-run.
function(persona_add_test name)
  cmake_parse_arguments(ARG "XVFB" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE Qt6::Test ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    PERSONA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PERSONA_BINARY_DIR="${PROJECT_BINARY_DIR}"
    PERSONA_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  persona_warnings(${name})
  if(ARG_XVFB)
    find_program(XVFB_RUN xvfb-run REQUIRED)
    add_test(NAME ${name} COMMAND ${XVFB_RUN} -a -s "-screen 0 1920x1080x24" $<TARGET_FILE:${name}>)
  else()
    add_test(NAME ${name} COMMAND ${name})
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  if(ARG_XVFB)
    set(_platform xcb)
  else()
    set(_platform offscreen)
  endif()
  # The CTest TIMEOUT is the one limit: QtTest's own per-function limit (300 s by default,
  # which a slow test function on a loaded machine passes) is set to the same.
  math(EXPR _function_timeout_ms "${ARG_TIMEOUT} * 1000")
  # A QtTest QSKIP prints "SKIP   : ..." and still exits 0: report it as skipped, not passed.
  set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
    SKIP_REGULAR_EXPRESSION "SKIP   : "
    ENVIRONMENT "QT_QPA_PLATFORM=${_platform};PERSONA_CLI=${PROJECT_BINARY_DIR}/bin/persona;QTEST_FUNCTION_TIMEOUT=${_function_timeout_ms}")
endfunction()

# persona_embed_resources(<target> FILES f1 f2 ...)
# Compiles the listed files (paths relative to resources/) into <target> so that the
# engine finds its standard data without a run-time path. Look-up: persona::resource().
function(persona_embed_resources target)
  cmake_parse_arguments(ARG "" "" "FILES" ${ARGN})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/embedded_resources.cpp)
  set(abs_files)
  foreach(f IN LISTS ARG_FILES)
    list(APPEND abs_files ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  endforeach()
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}
            "-DFILES=${ARG_FILES}" -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
    DEPENDS ${abs_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
    COMMENT "Embedding resources" VERBATIM)
  add_library(${target} STATIC ${out})
endfunction()
