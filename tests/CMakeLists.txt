set(CMAKE_AUTOMOC ON)
# Engine unit tests, CLI end-to-end tests and studio GUI tests, all QtTest, all in CTest.
persona_add_test(test_core SOURCES engine/test_core.cpp LIBS persona_core LABELS engine)
persona_add_test(test_prep SOURCES engine/test_prep.cpp LIBS persona_prep LABELS engine)
persona_add_test(test_cli_prep SOURCES cli/test_cli_prep.cpp
                 LIBS persona_prep nlohmann_json::nlohmann_json LABELS cli)
add_dependencies(test_cli_prep persona)
