doppel_tests(stream unit LABELS threaded SOURCES camera_unplug_test.cpp pipeline_test.cpp queue_test.cpp)
doppel_tests(stream unit SOURCES stats_test.cpp)
