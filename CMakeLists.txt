cmake_minimum_required(VERSION 3.24)
# C is needed: PCL's VTK import refers to MPI::MPI_C (see docs/platform.md).
project(PersonaStudio VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Facial motion style transfer: Persona engine, CLI and studio")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

# Engine layers may only use the layers below them.
set_property(GLOBAL PROPERTY GLOBAL_DEPENDS_NO_CYCLES ON)

option(PERSONA_BUILD_STUDIO "Build the Qt6 + VTK studio" ON)
option(PERSONA_BUILD_TESTS "Build the test suite" ON)
# Stand-alone benchmark programs (bench_studio_load, with the studio). The engine's speed
# figures come from `persona bench ...`, which is always built.
option(PERSONA_BUILD_BENCHMARKS "Build stand-alone benchmark programs (bench_studio_load)" ON)
option(PERSONA_BUILD_FUZZERS "Build the libFuzzer targets (clang; the fuzz preset)" OFF)

# Every program records only the shared libraries it really uses (start-up time: each one
# costs loading and relocation at every start; README "Start-up time").
add_link_options("LINKER:--as-needed")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PersonaDependencies)
include(PersonaHelpers)

add_subdirectory(resources)
add_subdirectory(engine)
if(PERSONA_BUILD_STUDIO AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/studio/CMakeLists.txt)
  add_subdirectory(studio)
endif()
# Installation rules and the Debian package (after the targets they install).
add_subdirectory(packaging)
if(PERSONA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PERSONA_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
