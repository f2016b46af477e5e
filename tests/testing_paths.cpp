// The build's paths for the tests. Only this file is compiled with them, so every other test object
// is the same wherever the checkout is (ccache shares them between clones).
#include "testing.h"

namespace doppel::testing {

std::filesystem::path shared_default_dir() { return DOPPEL_SHARED_DEFAULT; }
std::filesystem::path source_dir() { return DOPPEL_SOURCE_DIR; }
std::filesystem::path cli_path() { return DOPPEL_CLI; }

}  // namespace doppel::testing
