doppel_tests(eval unit SOURCES acceptance_window_test.cpp frechet_distance_test.cpp image_metrics_test.cpp
             paper_tables_test.cpp
             statistics_test.cpp video_scores_test.cpp)
# The eval-fit harness over a mocap take, and the synthetic benchmark written to disk.
doppel_tests(eval integration SOURCES fit_evaluation_test.cpp synth_test.cpp)
