doppel_tests(core unit SOURCES camera_test.cpp config_test.cpp percentile_test.cpp)
