#include "stream/resources.h"

#include <malloc.h>

#include <fstream>
#include <string>

namespace doppel::stream {

bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  return static_cast<bool>(out << "5" << std::flush);
}

namespace {

// A "Key: N kB" line of /proc/self/status, in bytes; 0 if absent.
int64_t status_bytes(const std::string& wanted) {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == wanted) {
      int64_t kb = 0;
      in >> kb;
      return kb * 1024;
    }
    std::getline(in, key);
  }
  return 0;
}

}  // namespace

int64_t peak_rss_bytes() { return status_bytes("VmHWM:"); }

int64_t rss_bytes() { return status_bytes("VmRSS:"); }

void release_free_memory() {
  malloc_trim(0);
}

}  // namespace doppel::stream
