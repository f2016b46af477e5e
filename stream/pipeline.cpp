#include "stream/pipeline.h"

#include <pthread.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <spdlog/spdlog.h>

#include "core/clock.h"
#include "stream/packet_queue.h"
#include "stream/resources.h"
#include "stream/stage_chain.h"
#include "stream/trace.h"

namespace doppel::stream {

struct Pipeline::Impl {
  std::vector<std::unique_ptr<PacketQueue>> queues;  // queue i feeds thread i+1
  std::unique_ptr<Trace> trace;
  std::mutex error_mutex;
  RunResult result;
  std::atomic<int> stop_mode{static_cast<int>(StopMode::none)};
  // Written by the source thread only, merged into the stats after it has joined.
  int64_t frames_in = 0;
  std::map<std::string, int64_t> drops;
  int64_t start_ns = 0;
  // Process CPU before the first read (source thread) and after the latest write (sink thread);
  // each thread's own CPU, index as the stats' names. Read after the threads have joined.
  int64_t cpu_first_read = 0, cpu_last_write = 0;
  std::vector<int64_t> thread_cpu;
  // The same, as each thread last published it (after each frame), for progress() during the run.
  std::unique_ptr<std::atomic<int64_t>[]> cpu_so_far;
  size_t threads = 0;
  void publish_cpu(size_t i) { cpu_so_far[i].store(thread_cpu_ns(), std::memory_order_relaxed); }
  // No queue holds more than the packet just pushed: the stages have caught up.
  bool drained() const {
    return std::all_of(queues.begin(), queues.end(), [](const auto& q) { return q->size() <= 1; });
  }
};

Pipeline::Pipeline(std::unique_ptr<io::Source> source, std::vector<std::unique_ptr<Stage>> stages,
                   std::unique_ptr<io::Sink> sink, PipelineOptions options)
    : source_(std::move(source)),
      stages_(std::move(stages)),
      sink_(std::move(sink)),
      options_(std::move(options)),
      impl_(std::make_unique<Impl>()) {
  std::vector<StageContract> chain;
  for (const auto& s : stages_) chain.push_back(s->contract());
  if (const auto gap = find_gap(chain, options_.camera.has_value()))
    throw std::logic_error("pipeline: " + describe(*gap, stages_[gap->stage]->name()));
  impl_->threads = stages_.size() + 2;
  impl_->cpu_so_far = std::make_unique<std::atomic<int64_t>[]>(impl_->threads);
  for (size_t i = 0; i < impl_->threads; ++i) impl_->cpu_so_far[i].store(0);
  std::vector<std::string> names{"source"};
  for (const auto& s : stages_) names.push_back(s->name());
  names.push_back("sink");
  stats_ = std::make_unique<RunStats>(names);
  for (size_t i = 0; i + 1 < names.size(); ++i) {
    impl_->queues.push_back(std::make_unique<PacketQueue>(options_.queue_capacity));
  }
}

Pipeline::~Pipeline() = default;

void Pipeline::request_stop(StopMode mode) {
  int want = static_cast<int>(mode);
  int cur = impl_->stop_mode.load();
  while (want > cur && !impl_->stop_mode.compare_exchange_weak(cur, want)) {
  }
  stop_reading_.store(true);
  if (mode == StopMode::abandon) abort_.store(true);
}

Progress Pipeline::progress() const {
  Progress p{offered_.load(), dropped_.load(), written_.load(), {}};
  for (size_t i = 0; i < impl_->threads; ++i) p.thread_cpu_ns.push_back(impl_->cpu_so_far[i].load(std::memory_order_relaxed));
  return p;
}

void Pipeline::fail(const Error& e, EndReason reason) {
  std::lock_guard lock(impl_->error_mutex);
  if (impl_->result.error) return;
  impl_->result.error = e;
  impl_->result.reason = reason;
}

void Pipeline::run_source() {
  PacketQueue& out = *impl_->queues.front();
  const VideoInfo& info = source_->info();
  const bool drop = options_.drop_when_full || options_.pace;
  const double period_ns = info.fps.valid() ? 1e9 / info.fps.value() : 0.0;
  int64_t index = 0;
  // A live run hands the allocator's free pages back (stream/resources.h) once a backlog has
  // drained, and every 10 s of stream besides: what the stages free after the queues drained (a
  // lookahead's frames) would otherwise stay resident.
  bool backlog = false;  // frames were dropped since memory was last handed back
  const int64_t trim_every =
      period_ns > 0 ? std::max<int64_t>(1, std::llround(10e9 / period_ns)) : 300;
  impl_->cpu_first_read = process_cpu_ns();
  try {
    while (!stop_reading_.load() && (options_.max_frames < 0 || index < options_.max_frames)) {
      auto packet = std::make_unique<FramePacket>();
      io::FrameMeta meta;
      if (options_.pace && period_ns > 0) {
        auto due = impl_->start_ns + static_cast<int64_t>(static_cast<double>(index) * period_ns);
        std::this_thread::sleep_for(std::chrono::nanoseconds(due - now_ns()));
      }
      int64_t start = now_ns();
      if (!source_->read(packet->image, meta)) break;
      int64_t end = now_ns();
      if (packet->image.cols != info.width || packet->image.rows != info.height) {
        throw InputError(info.description + ": frame size changed at frame " +
                         std::to_string(index) + ": " + std::to_string(info.width) + "x" +
                         std::to_string(info.height) + " -> " + std::to_string(packet->image.cols) +
                         "x" + std::to_string(packet->image.rows));
      }
      impl_->drops["device"] += meta.dropped_by_device;
      impl_->drops["corrupt"] += meta.dropped_corrupt;
      dropped_ += meta.dropped_by_device + meta.dropped_corrupt;
      packet->index = index++;
      packet->pts = meta.pts;
      // A paced file frame is "captured" when it is due, as a camera frame would be.
      packet->capture_ns = meta.capture_ns ? meta.capture_ns : start;
      packet->timings.push_back({0, start, end});
      ++impl_->frames_in;
      ++offered_;
      impl_->publish_cpu(0);
      if (drop) {
        if (!out.try_push(packet)) {
          ++impl_->drops["queue_full"];
          ++dropped_;
          backlog = true;
        } else if ((backlog && impl_->drained()) || index % trim_every == 0) {
          release_free_memory();
          backlog = false;
        }
      } else if (!out.push(std::move(packet), abort_)) {
        break;
      }
    }
    if (!stop_reading_.load() && options_.on_input_end) options_.on_input_end();
  } catch (const Cancelled&) {
    // A stop request interrupted a blocking read: an ordinary end.
  } catch (const Error& e) {
    fail(e, EndReason::error);
  } catch (const std::exception& e) {
    fail(Error(ExitCode::failure, std::string("source: ") + e.what()), EndReason::error);
  }
  impl_->thread_cpu.front() = thread_cpu_ns();
  impl_->publish_cpu(0);
  out.push(nullptr, abort_);
}

void Pipeline::run_stage(size_t i) {
  Stage& stage = *stages_[i - 1];
  PacketQueue& in = *impl_->queues[i - 1];
  PacketQueue& out = *impl_->queues[i];
  const int id = static_cast<int>(i);
  Emit emit = [&](PacketPtr p) {
    for (auto& t : p->timings) {
      if (t.stage == id) t.end_ns = now_ns();
    }
    out.push(std::move(p), abort_);
  };
  try {
    PacketPtr packet;
    while (in.pop(packet, abort_)) {
      if (!packet) {
        stage.flush(emit);
        break;
      }
      packet->timings.push_back({id, now_ns(), 0});
      stage.process(std::move(packet), emit);
      impl_->publish_cpu(i);
    }
  } catch (const Error& e) {
    fail(e, EndReason::error);
    request_stop(StopMode::abandon);  // a dropping or paced source checks only the stop flag
  } catch (const std::exception& e) {
    fail(Error(ExitCode::failure, stage.name() + ": " + e.what()), EndReason::error);
    request_stop(StopMode::abandon);
  }
  impl_->thread_cpu[i] = thread_cpu_ns();
  impl_->publish_cpu(i);
  out.push(nullptr, abort_);
}

void Pipeline::run_sink() {
  PacketQueue& in = *impl_->queues.back();
  const int id = static_cast<int>(stages_.size() + 1);
  PacketPtr packet;
  try {
    while (in.pop(packet, abort_)) {
      if (!packet) break;
      int64_t start = now_ns();
      sink_->write(packet->image);
      int64_t end = now_ns();
      packet->timings.push_back({id, start, end});
      stats_->record(*packet, end);
      if (options_.on_written) options_.on_written(*packet, end);
      impl_->cpu_last_write = process_cpu_ns();
      ++written_;
      impl_->publish_cpu(stages_.size() + 1);
      if (impl_->trace) impl_->trace->add(*packet);
      packet.reset();
    }
    sink_->close();
  } catch (const BrokenPipe& e) {
    fail(e, EndReason::broken_pipe);
    request_stop(StopMode::abandon);
  } catch (const Error& e) {
    fail(e, EndReason::error);
    request_stop(StopMode::abandon);
  } catch (const std::exception& e) {
    fail(Error(ExitCode::output, std::string("sink: ") + e.what()), EndReason::error);
    request_stop(StopMode::abandon);
  }
  impl_->thread_cpu.back() = thread_cpu_ns();
  impl_->publish_cpu(stages_.size() + 1);
}

RunResult Pipeline::run() {
  VideoInfo info = source_->info();
  // The stages and the sink see how many frames this run carries, not how many the input holds.
  if (options_.max_frames >= 0 && (info.frame_count < 0 || info.frame_count > options_.max_frames)) {
    info.frame_count = options_.max_frames;
  }
  if (options_.camera) info.camera = options_.camera;
  for (auto& stage : stages_) info = stage->open(info);
  sink_->open(info);

  impl_->start_ns = now_ns();
  impl_->thread_cpu.assign(stages_.size() + 2, 0);
  reset_peak_rss();
  if (!options_.trace_path.empty()) {
    impl_->trace = std::make_unique<Trace>(stats_->stage_names(), impl_->start_ns);
  }
  // Each thread named as its stats are (top -H, perf and gdb show it; threads it starts inherit it).
  const std::vector<std::string>& names = stats_->stage_names();
  auto named = [&names](size_t i, auto body) {
    return [name = names[i].substr(0, 15), body] {
      pthread_setname_np(pthread_self(), name.c_str());
      body();
    };
  };
  std::vector<std::thread> threads;
  threads.emplace_back(named(0, [this] { run_source(); }));
  for (size_t i = 1; i <= stages_.size(); ++i) threads.emplace_back(named(i, [this, i] { run_stage(i); }));
  threads.emplace_back(named(stages_.size() + 1, [this] { run_sink(); }));
  for (auto& t : threads) t.join();
  stats_->set_wall_time(impl_->start_ns, now_ns());
  stats_->set_cpu(std::max<int64_t>(0, impl_->cpu_last_write - impl_->cpu_first_read), impl_->thread_cpu);
  stats_->set_peak_rss(peak_rss_bytes());

  stats_->count_in(impl_->frames_in);
  for (const auto& [reason, count] : impl_->drops) stats_->drop(reason, count);
  // Frames read and neither written nor dropped at the source were abandoned in flight: counted,
  // so that frames in = out + dropped holds for an abandoned run too (an error's summary says why
  // the rest is missing).
  if (abort_.load() && !impl_->result.error) {
    stats_->drop("abandoned", impl_->frames_in - stats_->frames_out() - impl_->drops["queue_full"]);
  }

  // An abandoned run still closes its output so what was written is a valid file.
  try {
    sink_->close();
  } catch (const Error& e) {
    fail(e, EndReason::error);
  }
  if (impl_->trace) {
    try {
      impl_->trace->write(options_.trace_path);
    } catch (const Error& e) {
      fail(e, EndReason::error);
    }
  }
  if (!impl_->result.error && impl_->stop_mode.load() != static_cast<int>(StopMode::none)) {
    impl_->result.reason = EndReason::interrupted;
  }
  return impl_->result;
}

}  // namespace doppel::stream
