set(CMAKE_AUTOMOC ON)
# Engine unit tests, CLI end-to-end tests and studio GUI tests, all QtTest, all in CTest.
persona_add_test(test_core SOURCES engine/test_core.cpp LIBS persona_core PNG::PNG JPEG::JPEG
                 LABELS engine)
persona_add_test(test_scan_io SOURCES engine/test_scan_io.cpp LIBS persona_scan LABELS engine)
persona_add_test(test_synth SOURCES engine/test_synth.cpp LIBS persona_synth LABELS engine)
persona_add_test(test_cli_synth SOURCES cli/test_cli_synth.cpp LIBS persona_scan LABELS "cli;slow"
                 TIMEOUT 900)
add_dependencies(test_cli_synth persona)
persona_add_test(test_prep SOURCES engine/test_prep.cpp LIBS persona_prep nlohmann_json::nlohmann_json
                 LABELS engine)
persona_add_test(test_cli_prep SOURCES cli/test_cli_prep.cpp
                 LIBS persona_prep nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(test_cli_prep persona)
persona_add_test(test_prep_synth SOURCES engine/test_prep_synth.cpp
                 LIBS persona_prep persona_synth nlohmann_json::nlohmann_json LABELS engine)
persona_add_test(test_track SOURCES engine/test_track.cpp support/fake_plugin.h
  LIBS persona_track LABELS engine)
persona_add_test(test_track_corrections SOURCES engine/test_track_corrections.cpp
  LIBS persona_track LABELS engine)
persona_add_test(test_track_calibration SOURCES engine/test_track_calibration.cpp
  LIBS persona_track nlohmann_json::nlohmann_json LABELS engine)
persona_add_test(test_cli_calibrate SOURCES cli/test_cli_calibrate.cpp
  LIBS persona_track persona_synth Qt6::Core LABELS cli)
add_dependencies(test_cli_calibrate persona)
persona_add_test(test_cli_correct_track SOURCES cli/test_cli_correct_track.cpp
  LIBS persona_track persona_workspace Qt6::Core LABELS cli)
add_dependencies(test_cli_correct_track persona)
persona_add_test(test_track_cli SOURCES cli/test_track_cli.cpp support/fake_plugin.h
  LIBS persona_track opencv_core opencv_videoio LABELS cli)
add_dependencies(test_track_cli persona)
persona_add_test(test_cli_landmarks SOURCES cli/test_cli_landmarks.cpp support/fake_plugin.h
  LIBS persona_prep Qt6::Core LABELS cli)
add_dependencies(test_cli_landmarks persona)
persona_add_test(test_track_megamind SOURCES cli/test_track_megamind.cpp
  LIBS persona_track LABELS "cli;slow" TIMEOUT 900)
add_dependencies(test_track_megamind persona)
persona_add_test(test_track_human SOURCES cli/test_track_human.cpp
  LIBS persona_track LABELS "cli;slow" TIMEOUT 900)
add_dependencies(test_track_human persona)
persona_add_test(test_workspace SOURCES engine/test_workspace.cpp LIBS persona_workspace SQLite::SQLite3
                 LABELS engine)
# Persona curation (issue 11): the operations, and their store in the workspace.
persona_add_test(test_curate SOURCES engine/test_curate.cpp support/curation_persona.h
                 LIBS persona_persona nlohmann_json::nlohmann_json LABELS engine)
persona_add_test(test_workspace_curation SOURCES engine/test_workspace_curation.cpp
                 support/curation_persona.h
                 LIBS persona_workspace SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS engine)
# Track corrections (issue 11 item 6) in the workspace.
persona_add_test(test_workspace_track_corrections SOURCES engine/test_workspace_track_corrections.cpp
                 LIBS persona_workspace SQLite::SQLite3 LABELS engine)
persona_add_test(test_cli_curate SOURCES cli/test_cli_curate.cpp support/curation_persona.h
                 LIBS persona_persona nlohmann_json::nlohmann_json Qt6::Core LABELS cli)
add_dependencies(test_cli_curate persona)
# A small synthetic scan database written with the engine's writers (workspace and studio tests).
add_library(persona_tiny_database STATIC studio/tiny_database.cpp)
target_include_directories(persona_tiny_database PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/studio)
target_link_libraries(persona_tiny_database PUBLIC persona_prep)
persona_warnings(persona_tiny_database)
persona_add_test(test_scan_view SOURCES engine/test_scan_view.cpp
                 LIBS persona_workspace persona_tiny_database LABELS engine)
if(TARGET persona_studio_logic)
  # The studio's logic library alone (Qt6::Core, no display).
  persona_add_test(test_studio_logic SOURCES studio/test_studio_logic.cpp
                   LIBS persona_studio_logic persona_tiny_database LABELS studio)
  # The Persona mode's logic (curation), compared with `persona curate`.
  persona_add_test(test_curation_logic SOURCES studio/test_curation_logic.cpp
                   support/curation_persona.h LIBS persona_studio_logic LABELS studio)
  add_dependencies(test_curation_logic persona)
  # The studio's Pipeline against the CLI, cancelling a job, the Training view's data.
  persona_add_test(test_studio_pipeline SOURCES studio/test_studio_pipeline.cpp
                   LIBS persona_studio_logic nlohmann_json::nlohmann_json opencv_core opencv_videoio
                   LABELS studio TIMEOUT 900)
  add_dependencies(test_studio_pipeline persona)
endif()
if(TARGET persona_studio_lib)
  persona_add_test(test_studio SOURCES studio/test_studio.cpp
                   LIBS persona_studio_lib persona_tiny_database persona_synth LABELS studio XVFB TIMEOUT 600)
  # The Persona mode (curation) under Xvfb; its fixture runs the persona tool.
  persona_add_test(test_studio_curation SOURCES studio/test_studio_curation.cpp
                   support/curation_persona.h LIBS persona_studio_lib persona_learn
                   persona_tiny_database
                   LABELS studio XVFB TIMEOUT 600)
  add_dependencies(test_studio_curation persona)
  # The Track mode: landmark correction on a track's video frames (issue 11 item 6).
  persona_add_test(test_studio_track SOURCES studio/test_studio_track.cpp
                   LIBS persona_studio_lib LABELS studio XVFB TIMEOUT 600)
  add_dependencies(test_studio_track persona)
  # The Training mode's charts and the Pipeline dock on a small trained model (screenshots).
  persona_add_test(test_studio_training SOURCES studio/test_studio_training.cpp
                   LIBS persona_studio_lib nlohmann_json::nlohmann_json LABELS studio XVFB TIMEOUT 900)
  add_dependencies(test_studio_training persona)
  if(PERSONA_BUILD_BENCHMARKS)
    add_executable(bench_studio_load studio/bench_studio_load.cpp)
    target_link_libraries(bench_studio_load PRIVATE persona_studio_lib persona_synth Qt6::Test)
    set_target_properties(bench_studio_load PROPERTIES AUTOMOC ON)
    persona_warnings(bench_studio_load)
  endif()
endif()
# The studio's Preview mode: its logic without a display, its widgets under Xvfb, and the
# frames per second of the three panes (bench_studio_preview, under xvfb-run).
if(TARGET persona_studio_logic)
  persona_add_test(test_studio_preview_logic SOURCES studio/test_studio_preview_logic.cpp
                   LIBS persona_studio_logic persona_learn persona_prep LABELS studio TIMEOUT 600)
  add_dependencies(test_studio_preview_logic persona)
endif()
if(TARGET persona_studio_lib)
  persona_add_test(test_studio_preview SOURCES studio/test_studio_preview.cpp
                   LIBS persona_studio_lib persona_learn persona_prep LABELS studio XVFB TIMEOUT 600)
  add_dependencies(test_studio_preview persona)
  if(PERSONA_BUILD_BENCHMARKS)
    add_executable(bench_studio_preview studio/bench_studio_preview.cpp)
    target_link_libraries(bench_studio_preview PRIVATE persona_studio_lib persona_learn persona_prep
                          Qt6::Test)
    target_include_directories(bench_studio_preview PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    set_target_properties(bench_studio_preview PROPERTIES AUTOMOC ON)
    target_compile_definitions(bench_studio_preview PRIVATE
      PERSONA_BINARY_DIR="${PROJECT_BINARY_DIR}")
    add_dependencies(bench_studio_preview persona)
    persona_warnings(bench_studio_preview)
  endif()
endif()
persona_add_test(test_cli_prep_workspace SOURCES cli/test_cli_prep_workspace.cpp
                 LIBS persona_workspace LABELS cli)
add_dependencies(test_cli_prep_workspace persona)
persona_add_test(test_registration SOURCES engine/test_registration.cpp
  LIBS persona_learn persona_synth LABELS engine)
persona_add_test(test_learn SOURCES engine/test_learn.cpp
  LIBS persona_learn nlohmann_json::nlohmann_json LABELS engine TIMEOUT 600)
# Training from a work folder, its report read back, samples in principal components.
persona_add_test(test_train_work SOURCES engine/test_train_work.cpp LIBS persona_learn LABELS engine)
persona_add_test(test_cli_learn SOURCES cli/test_cli_learn.cpp
  LIBS persona_learn nlohmann_json::nlohmann_json Qt6::Core LABELS cli TIMEOUT 600)
add_dependencies(test_cli_learn persona)
persona_add_test(test_cli_learn_synth SOURCES cli/test_cli_learn_synth.cpp
  LIBS persona_core nlohmann_json::nlohmann_json Qt6::Core LABELS "cli;slow" TIMEOUT 1200)
add_dependencies(test_cli_learn_synth persona)
# Reliability findings of issue 12: hostile files, checked integers, error types, work folders.
persona_add_test(test_robust SOURCES engine/test_robust.cpp
  LIBS persona_learn persona_prep persona_track persona_synth nlohmann_json::nlohmann_json
  LABELS engine)
target_include_directories(test_robust PRIVATE ${PROJECT_SOURCE_DIR}/engine/src)  # core/json_fields.h
persona_add_test(test_cli_robust SOURCES cli/test_cli_robust.cpp
  LIBS persona_learn persona_prep persona_scan nlohmann_json::nlohmann_json Qt6::Core
  LABELS cli TIMEOUT 900)
add_dependencies(test_cli_robust persona)
persona_add_test(test_cloud_export SOURCES engine/test_cloud_export.cpp
                 LIBS persona_io persona_synth persona_pcl_io LABELS engine)
# Installs the build into a temporary prefix and runs the installed persona from there.
persona_add_test(test_install SOURCES cli/test_install.cpp
                 LIBS persona_track nlohmann_json::nlohmann_json LABELS "cli;install" TIMEOUT 600)
target_compile_definitions(test_install PRIVATE PERSONA_CMAKE_COMMAND="${CMAKE_COMMAND}")
add_dependencies(test_install persona)
if(TARGET persona-studio)
  target_compile_definitions(test_install PRIVATE PERSONA_INSTALLS_STUDIO)
  add_dependencies(test_install persona-studio)
endif()
persona_add_test(test_synth_performance SOURCES engine/test_synth_performance.cpp
                 LIBS persona_synth LABELS engine)
persona_add_test(test_cli_synth_performance SOURCES cli/test_cli_synth_performance.cpp
                 LIBS persona_track LABELS cli)
add_dependencies(test_cli_synth_performance persona)
persona_add_test(test_synth_performance_tracked SOURCES cli/test_synth_performance_tracked.cpp
                 LIBS persona_track LABELS "cli;slow" TIMEOUT 900)
add_dependencies(test_synth_performance_tracked persona)
persona_add_test(test_persona SOURCES engine/test_persona.cpp
  LIBS persona_persona nlohmann_json::nlohmann_json LABELS engine TIMEOUT 600)
persona_add_test(test_persona_evaluate SOURCES engine/test_persona_evaluate.cpp
  LIBS persona_persona nlohmann_json::nlohmann_json LABELS engine)
persona_add_test(test_cli_evaluate SOURCES cli/test_cli_evaluate.cpp LIBS persona_core Qt6::Core
  LABELS cli)
add_dependencies(test_cli_evaluate persona)
persona_add_test(test_cli_persona SOURCES cli/test_cli_persona.cpp
  LIBS persona_learn nlohmann_json::nlohmann_json Qt6::Core LABELS cli TIMEOUT 600)
add_dependencies(test_cli_persona persona)
persona_add_test(test_cli_persona_synth SOURCES cli/test_cli_persona_synth.cpp
  LIBS persona_core nlohmann_json::nlohmann_json Qt6::Core LABELS "cli;slow" TIMEOUT 1200)
add_dependencies(test_cli_persona_synth persona)
# Issue 10: avatars (deformation, rendering, bad meshes and bindings).
persona_add_test(test_avatar SOURCES engine/test_avatar.cpp
  LIBS persona_avatar nlohmann_json::nlohmann_json LABELS engine)
persona_add_test(test_cli_preview SOURCES cli/test_cli_preview.cpp
  LIBS persona_learn persona_prep persona_workspace LABELS cli TIMEOUT 900)
add_dependencies(test_cli_preview persona)
persona_add_test(test_cli_demo SOURCES cli/test_cli_demo.cpp
  LIBS persona_core nlohmann_json::nlohmann_json Qt6::Core LABELS "cli;slow" TIMEOUT 1200)
add_dependencies(test_cli_demo persona)
persona_add_test(test_export SOURCES engine/test_export.cpp
  LIBS persona_export nlohmann_json::nlohmann_json LABELS engine)
persona_add_test(test_cli_export SOURCES cli/test_cli_export.cpp
  LIBS persona_avatar nlohmann_json::nlohmann_json Qt6::Core LABELS cli TIMEOUT 600)
add_dependencies(test_cli_export persona)
persona_add_test(test_shape_from_motion SOURCES engine/test_shape_from_motion.cpp
  LIBS persona_persona nlohmann_json::nlohmann_json LABELS engine TIMEOUT 600)
persona_add_test(test_pose SOURCES engine/test_pose.cpp
  LIBS persona_persona LABELS engine TIMEOUT 600)
persona_add_test(test_cli_real_video SOURCES cli/test_cli_real_video.cpp
  LIBS persona_persona nlohmann_json::nlohmann_json Qt6::Core LABELS cli TIMEOUT 600)
add_dependencies(test_cli_real_video persona)
