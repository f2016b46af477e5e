#include "stream/stats.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace doppel::stream {

Percentiles Series::summary() const {
  Percentiles p;
  p.count = samples_.size();
  if (samples_.empty()) return p;
  std::vector<int64_t> s = samples_;
  std::sort(s.begin(), s.end());
  // Nearest-rank percentiles: the reported value is one that was actually observed.
  auto rank = [&](double q) {
    size_t k = static_cast<size_t>(std::ceil(q * static_cast<double>(s.size())));
    return static_cast<double>(s[std::clamp<size_t>(k, 1, s.size()) - 1]) / 1e6;
  };
  p.p50 = rank(0.50);
  p.p95 = rank(0.95);
  p.p99 = rank(0.99);
  p.max = static_cast<double>(s.back()) / 1e6;
  double sum = 0;
  for (auto v : s) sum += static_cast<double>(v);
  p.mean = sum / static_cast<double>(s.size()) / 1e6;
  return p;
}

RunStats::RunStats(std::vector<std::string> stage_names)
    : names_(std::move(stage_names)),
      stages_(names_.size()),
      hops_(names_.empty() ? 0 : names_.size() - 1) {}

void RunStats::record(const FramePacket& packet, int64_t written_ns) {
  ++frames_out_;
  written_ns_.push_back(written_ns);
  last_capture_ns_ = packet.capture_ns;
  if (packet.status == PacketStatus::failed) ++frames_failed_;
  latency_.add(written_ns - packet.capture_ns);
  const StageTiming* previous = nullptr;
  for (const auto& t : packet.timings) {
    if (t.stage < 0 || static_cast<size_t>(t.stage) >= stages_.size()) continue;
    stages_[t.stage].add(t.end_ns - t.start_ns);
    if (previous && t.stage == previous->stage + 1) hops_[previous->stage].add(t.start_ns - previous->end_ns);
    previous = &t;
  }
}

void RunStats::drop(const std::string& reason, int64_t n) {
  if (n > 0) drops_[reason] += n;
}

int64_t RunStats::dropped() const {
  int64_t n = 0;
  for (const auto& [reason, count] : drops_) n += count;
  return n;
}

double RunStats::fps() const {
  return wall_ns_ > 0 ? static_cast<double>(frames_out_) * 1e9 / static_cast<double>(wall_ns_) : 0.0;
}

double RunStats::cpu_ms_per_frame() const {
  return frames_out_ > 0 ? static_cast<double>(cpu_ns_) / 1e6 / static_cast<double>(frames_out_) : 0.0;
}

double RunStats::stage_cpu_ms_per_frame(size_t i) const {
  if (frames_out_ <= 0 || i >= stage_cpu_ns_.size()) return 0.0;
  return static_cast<double>(stage_cpu_ns_[i]) / 1e6 / static_cast<double>(frames_out_);
}

double RunStats::steady_fps() const {
  if (written_ns_.size() < 2) return 0.0;
  const int64_t first = written_ns_.front();
  const auto steady_end = std::upper_bound(written_ns_.begin(), written_ns_.end(), last_capture_ns_);
  const auto in_span = steady_end - written_ns_.begin();
  if (in_span < 2) return fps();
  const int64_t last = *(steady_end - 1);
  return last > first ? static_cast<double>(in_span - 1) * 1e9 / static_cast<double>(last - first) : 0.0;
}

namespace {
// `cpu` < 0: no CPU column (latency, hops).
std::string row(const std::string& name, const Percentiles& p, double cpu = -1) {
  return fmt::format("  {:<22} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f} {:>8}\n", name, p.p50, p.p95,
                     p.p99, p.max, p.mean, cpu < 0 ? "" : fmt::format("{:.3f}", cpu));
}
nlohmann::json to_json(const Percentiles& p) {
  return {{"p50_ms", p.p50}, {"p95_ms", p.p95}, {"p99_ms", p.p99},
          {"max_ms", p.max}, {"mean_ms", p.mean}, {"count", p.count}};
}
}  // namespace

std::string RunStats::summary() const {
  std::string drops;
  for (const auto& [reason, count] : drops_) drops += fmt::format(", {} {}", count, reason);
  std::string s = fmt::format(
      "frames: {} in, {} out, {} dropped{}{} | {:.2f} s, {:.1f} fps\n", frames_in_, frames_out_,
      dropped(), drops.empty() ? "" : " (" + drops.substr(2) + ")",
      frames_failed_ ? fmt::format(", {} failed", frames_failed_) : "",
      static_cast<double>(wall_ns_) / 1e9, fps());
  s += fmt::format("cpu: {:.1f} ms per frame (all threads), peak RSS {:.0f} MB\n", cpu_ms_per_frame(), peak_rss_mb());
  s += fmt::format("  {:<22} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}\n", "time (ms)", "p50", "p95", "p99",
                   "max", "mean", "cpu");
  s += row("end-to-end latency", latency());
  for (size_t i = 0; i < stages_.size(); ++i) s += row("stage " + names_[i], stage(i), stage_cpu_ms_per_frame(i));
  for (size_t i = 0; i < hops_.size(); ++i) {
    s += row("hop " + names_[i] + "→" + names_[i + 1], hop(i));
  }
  return s;
}

nlohmann::json RunStats::to_json() const {
  nlohmann::json j;
  j["frames_in"] = frames_in_;
  j["frames_out"] = frames_out_;
  j["frames_failed"] = frames_failed_;
  j["dropped"] = dropped();
  j["drops"] = drops_;
  j["wall_s"] = static_cast<double>(wall_ns_) / 1e9;
  j["fps"] = fps();
  j["steady_fps"] = steady_fps();
  j["latency"] = stream::to_json(latency());
  j["cpu_ms_per_frame"] = cpu_ms_per_frame();
  j["peak_rss_mb"] = peak_rss_mb();
  j["stages"] = nlohmann::json::array();
  for (size_t i = 0; i < stages_.size(); ++i) {
    auto s = stream::to_json(stage(i));
    s["name"] = names_[i];
    s["cpu_ms_per_frame"] = stage_cpu_ms_per_frame(i);
    j["stages"].push_back(s);
  }
  j["hops"] = nlohmann::json::array();
  for (size_t i = 0; i < hops_.size(); ++i) {
    auto h = stream::to_json(hop(i));
    h["from"] = names_[i];
    h["to"] = names_[i + 1];
    j["hops"].push_back(h);
  }
  return j;
}

}  // namespace doppel::stream
