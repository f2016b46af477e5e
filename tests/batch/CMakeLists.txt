# The batch runners start real processes (bash, the task scripts) and, for the Slurm runner, a real
# one-node Slurm (tests/slurm_cluster.h); the jobs are small shell commands, so this runs under
# ASan too. The doppel commands on Slurm: tests/apps/slurm_test.cpp.
doppel_tests(batch integration SOURCES local_runner_test.cpp slurm_runner_test.cpp task_script_test.cpp)
