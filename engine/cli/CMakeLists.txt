add_executable(persona
  main.cpp common.cpp cmd_scan_info.cpp cmd_synth.cpp)
target_link_libraries(persona PRIVATE persona_synth persona_prep CLI11::CLI11 nlohmann_json::nlohmann_json)
target_sources(persona PRIVATE track_options.cpp cmd_track.cpp cmd_import.cpp cmd_track_info.cpp
  cmd_overlay.cpp cmd_bench_track.cpp)
target_link_libraries(persona PRIVATE persona_track)
target_sources(persona PRIVATE cmd_train.cpp cmd_classify.cpp cmd_bench_train.cpp)
target_link_libraries(persona PRIVATE persona_learn)
target_include_directories(persona PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_sources(persona PRIVATE cmd_mask_standard.cpp cmd_prep.cpp cmd_bench.cpp)
target_link_libraries(persona PRIVATE persona_prep persona_workspace)
target_sources(persona PRIVATE cmd_export_cloud.cpp)
target_link_libraries(persona PRIVATE persona_io)
persona_warnings(persona)
