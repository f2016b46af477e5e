// The script a step's tasks run: a bash job-array script (SLURM_ARRAY_TASK_ID picks the job) that
// clears a killed attempt's partial output, runs the command, renames the partial output when it
// succeeded (removes it when not) and writes the exit record (exit_record_path) last.
#pragma once

#include <string>

#include "batch/job.h"

namespace doppel::batch {

// `s` as one bash word.
std::string shell_quote(const std::string& s);

// Writes script_path(plan, step), executable. Throws OutputError naming the file.
void write_task_script(const Plan& plan, const Step& step);

}  // namespace doppel::batch
