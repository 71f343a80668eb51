set(CMAKE_AUTOMOC ON)
# Engine unit tests, CLI end-to-end tests and studio GUI tests, all QtTest, all in CTest.
persona_add_test(test_core SOURCES engine/test_core.cpp LIBS persona_core LABELS engine)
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
persona_add_test(test_track_cli SOURCES cli/test_track_cli.cpp support/fake_plugin.h
  LIBS persona_track opencv_core opencv_videoio LABELS cli)
persona_add_test(test_track_megamind SOURCES cli/test_track_megamind.cpp
  LIBS persona_track LABELS cli slow TIMEOUT 900)
persona_add_test(test_learn SOURCES engine/test_learn.cpp
  LIBS persona_learn nlohmann_json::nlohmann_json LABELS engine TIMEOUT 600)
persona_add_test(test_cli_learn SOURCES cli/test_cli_learn.cpp
  LIBS persona_learn nlohmann_json::nlohmann_json Qt6::Core LABELS cli TIMEOUT 600)
add_dependencies(test_cli_learn persona)
persona_add_test(test_cli_learn_synth SOURCES cli/test_cli_learn_synth.cpp
  LIBS persona_core nlohmann_json::nlohmann_json Qt6::Core LABELS "cli;slow" TIMEOUT 1200)
add_dependencies(test_cli_learn_synth persona)
