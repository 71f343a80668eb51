set(CMAKE_AUTOMOC ON)
# Engine unit tests, CLI end-to-end tests and studio GUI tests, all QtTest, all in CTest.
persona_add_test(test_core SOURCES engine/test_core.cpp LIBS persona_core LABELS engine)
persona_add_test(test_track SOURCES engine/test_track.cpp support/fake_plugin.h
  LIBS persona_track LABELS engine)
persona_add_test(test_track_cli SOURCES cli/test_track_cli.cpp support/fake_plugin.h
  LIBS persona_track opencv_core opencv_videoio LABELS cli)
persona_add_test(test_track_megamind SOURCES cli/test_track_megamind.cpp
  LIBS persona_track LABELS cli slow TIMEOUT 900)
