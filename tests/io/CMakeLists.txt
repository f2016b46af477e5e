doppel_tests(io unit SOURCES bvh_test.cpp constraints_file_test.cpp image_sink_test.cpp looping_source_test.cpp
             h264_sink_test.cpp json_fields_test.cpp motion_jsonl_test.cpp openpose_json_test.cpp
             target_file_test.cpp v4l2_device_test.cpp v4l2_sink_test.cpp
             v4l2_source_test.cpp y4m_header_test.cpp
             y4m_stream_test.cpp yuv_test.cpp)
# Each of these also opens a real photo or clip of ../shared/data/real.
doppel_tests(io integration SOURCES image_sequence_test.cpp open_test.cpp y4m_quality_test.cpp)
