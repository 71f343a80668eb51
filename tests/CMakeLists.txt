set(CMAKE_AUTOMOC ON)
# Engine unit tests, CLI end-to-end tests and studio GUI tests, all QtTest, all in CTest.
persona_add_test(test_core SOURCES engine/test_core.cpp LIBS persona_core LABELS engine)
persona_add_test(test_learn SOURCES engine/test_learn.cpp
  LIBS persona_learn nlohmann_json::nlohmann_json LABELS engine TIMEOUT 600)
persona_add_test(test_cli_learn SOURCES cli/test_cli_learn.cpp
  LIBS persona_learn nlohmann_json::nlohmann_json Qt6::Core LABELS cli TIMEOUT 600)
add_dependencies(test_cli_learn persona)
