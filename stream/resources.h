// The process's resident memory, now and at its peak per run: Linux keeps a high-water mark (VmHWM) that a run
// can reset at its start (/proc/self/clear_refs, "5").
#pragma once

#include <cstdint>

namespace doppel::stream {

// Resets the high-water mark to the current resident size; false where the kernel refuses.
bool reset_peak_rss();
// The high-water mark in bytes (since the last reset, else since the process started); 0 if unknown.
int64_t peak_rss_bytes();
// The resident size now, in bytes; 0 if unknown.
int64_t rss_bytes();
// Hands the allocator's free pages back to the system (glibc's malloc_trim). glibc keeps the pages
// of freed frames in its heaps for later allocations, so without this a backlog's frames would stay
// resident for the rest of the run.
void release_free_memory();

}  // namespace doppel::stream
