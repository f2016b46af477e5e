# The batch runners start real processes (bash and the task scripts); the Slurm runner with the
# real daemons is tested end to end (tests/apps/slurm_*).
doppel_tests(batch integration SOURCES local_runner_test.cpp task_script_test.cpp)
