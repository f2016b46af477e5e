# The solver is tested on eval's synthetic landmarks and targets, against the Ceres reference
# retargeter (tests/support).
set(link doppel::eval doppel::test_support)
doppel_tests(solver unit LINK ${link} SOURCES contacts_test.cpp motion_smoothing_test.cpp pose_fit_test.cpp
             retarget_stage_test.cpp retarget_test.cpp shape_consensus_test.cpp smoothing_spline_test.cpp)
# Whole solves of a stage: the Fit stage over synthetic clips, the target fit over rendered views,
# the retargeter over the CMU takes.
doppel_tests(solver integration LINK ${link} SOURCES fit_stage_test.cpp retarget_evaluation_test.cpp
             target_fit_test.cpp)
# The Fit stage's shape solve runs on a thread of its own.
doppel_tests(solver integration LABELS threaded LINK ${link} SOURCES fit_stage_solve_test.cpp)
# Studies: many solves from random starts or shapes, the streaming solve against the
# whole-sequence one, every CMU take and pair. Their code runs under ASan in the shorter tests above.
doppel_tests(solver e2e LINK ${link} SOURCES retarget_convergence_test.cpp retarget_evaluation_study_test.cpp
             retarget_streaming_test.cpp shape_consensus_study_test.cpp)
