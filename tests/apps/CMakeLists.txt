# The command line, run as a user runs it: every program needs the doppel binary; the eval CLI
# test builds small ONNX stand-ins for the LPIPS and I3D networks.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)
set(cli DEPENDS doppel LINK onnx onnx_proto)
# Commands on real data that run no pipeline, or stop before one starts.
doppel_tests(apps integration ${cli} SOURCES batch_cli_test.cpp bench_latency_flags_test.cpp bench_paper_folder_test.cpp
             build_target_cli_test.cpp cli_probe_test.cpp eval_cli_test.cpp eval_fit_cli_test.cpp
             fit_settings_test.cpp retarget_cli_test.cpp synth_cli_test.cpp)
# `doppel detect` runs the pipeline on a photo and the clip's first frames.
doppel_tests(apps integration LABELS threaded ${cli} SOURCES detect_cli_test.cpp)
# `doppel run` pipelines on short inputs: the only tests of the run command's stages wired together,
# its signals, sinks and failures, so they also run under ASan.
doppel_tests(apps e2e LABELS sanitize threaded ${cli} SOURCES cli_test.cpp fit_cli_test.cpp output_faults_test.cpp
             render_run_cli_test.cpp retarget_run_cli_test.cpp signal_phases_test.cpp)
doppel_tests(apps e2e LABELS threaded ${cli} SOURCES bench_latency_cli_test.cpp)
# Whole real clips through Detect and Fit, five more photos, the small paper benchmark: the same
# code as the tests above, over much more data. And inputs and outputs that are slow, not broken:
# seconds of waiting on code the tests above and the io tests' pipes already run under ASan.
# And `doppel batch --slurm` and `bench-paper --slurm` on a real one-node Slurm each test starts
# (scripts/slurm-local.sh): the same runs as the local ones, in tasks.
doppel_tests(apps e2e ${cli} SOURCES bench_paper_cli_test.cpp build_target_photos_test.cpp conservation_test.cpp
             detect_whole_clip_test.cpp fit_whole_clip_test.cpp person_gap_test.cpp slurm_test.cpp
             stall_faults_test.cpp unusual_poses_test.cpp)
