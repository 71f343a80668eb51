set(CMAKE_AUTOMOC ON)
# Engine unit tests, CLI end-to-end tests and studio GUI tests, all QtTest, all in CTest.
persona_add_test(test_core SOURCES engine/test_core.cpp LIBS persona_core LABELS engine)
persona_add_test(test_workspace SOURCES engine/test_workspace.cpp LIBS persona_workspace LABELS engine)
