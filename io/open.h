// Chooses a source or sink from the argument a user typed (DESIGN.md §3).
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "core/config.h"
#include "io/sink.h"
#include "io/source.h"

namespace doppel::io {

enum class SinkKind { y4m, raw, video_file, png_sequence, image, v4l2, null };

// `cancel`, when given, lets a blocking read on a pipe give up once it is set.
// Throws InputError/DeviceError/UsageError naming the input.
std::unique_ptr<Source> open_source(const std::string& spec, const Config& config,
                                    const std::atomic<bool>* cancel = nullptr);
SinkKind sink_kind(const std::string& spec);
// The sink is opened (and its path checked) by Sink::open once the format is known.
std::unique_ptr<Sink> make_sink(const std::string& spec, const Config& config);

// How arguments are interpreted, for --help.
std::string source_spec_help();
std::string sink_spec_help();

}  // namespace doppel::io
