doppel_tests(detect unit SOURCES converter_ops_test.cpp detection_decoding_test.cpp one_euro_filter_test.cpp
             person_policy_test.cpp tflite_reader_test.cpp)
# The BlazePose models on real photos and clips.
doppel_tests(detect integration SOURCES blazepose_models_test.cpp detect_stage_test.cpp model_conversion_test.cpp
             person_crossing_test.cpp pose_tracker_test.cpp)
