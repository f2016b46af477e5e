// The exit codes every subcommand documents in its --help, and how a command ends with one that
// is not an error.
#pragma once

#include <string>

namespace doppel::apps {

// Thrown by a command's callback for a non-error exit status (main returns its code); failures
// throw doppel::Error, whose code becomes the exit code.
struct Exit {
  int code;
};

std::string exit_codes_help();

}  // namespace doppel::apps
