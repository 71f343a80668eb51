add_executable(persona
  main.cpp common.cpp cmd_scan_info.cpp)
target_sources(persona PRIVATE track_options.cpp cmd_track.cpp cmd_import.cpp cmd_track_info.cpp
  cmd_overlay.cpp cmd_bench_track.cpp)
target_link_libraries(persona PRIVATE persona_track)
target_link_libraries(persona PRIVATE persona_scan CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(persona PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
persona_warnings(persona)
