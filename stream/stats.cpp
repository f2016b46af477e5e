#include "stream/stats.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/percentile.h"

namespace doppel::stream {

namespace {

constexpr int kBinBits = 8;                   // 256 bins per doubling
constexpr int64_t kExactBelow = 1 << kBinBits;  // durations below 256 ns have a bin each
constexpr int kTopExponent = 42;               // 2^42 ns (73 min) and beyond share the last doubling
constexpr size_t kBinCount = static_cast<size_t>(kTopExponent - kBinBits + 2) << kBinBits;

}  // namespace

size_t Series::bin_of(int64_t ns) {
  if (ns < kExactBelow) return static_cast<size_t>(std::max<int64_t>(ns, 0));
  const int exponent = std::min(63 - __builtin_clzll(static_cast<unsigned long long>(ns)), kTopExponent);
  const int64_t mantissa = std::min<int64_t>((ns >> (exponent - kBinBits)) - kExactBelow, kExactBelow - 1);
  return static_cast<size_t>((exponent - kBinBits + 1) << kBinBits) + static_cast<size_t>(mantissa);
}

double Series::middle_of(size_t bin) {
  if (bin < static_cast<size_t>(kExactBelow)) return static_cast<double>(bin);
  const int exponent = static_cast<int>(bin >> kBinBits) + kBinBits - 1;
  const double low = static_cast<double>(kExactBelow + static_cast<int64_t>(bin & (kExactBelow - 1)));
  return std::ldexp(low + 0.5, exponent - kBinBits);
}

void Series::add(int64_t ns) {
  ns = std::max<int64_t>(ns, 0);
  min_ = count_ == 0 ? ns : std::min(min_, ns);
  max_ = count_ == 0 ? ns : std::max(max_, ns);
  sum_ += ns;
  ++count_;
  if (bins_.empty() && samples_.size() < kExactSamples) {
    samples_.push_back(ns);
    return;
  }
  if (bins_.empty()) {
    bins_.assign(kBinCount, 0);
    for (int64_t v : samples_) ++bins_[bin_of(v)];
    samples_ = {};
  }
  ++bins_[bin_of(ns)];
}

std::vector<std::pair<double, int64_t>> Series::distribution() const {
  std::vector<std::pair<double, int64_t>> out;
  if (bins_.empty()) {
    std::vector<int64_t> s = samples_;
    std::sort(s.begin(), s.end());
    for (int64_t v : s) out.emplace_back(static_cast<double>(v) / 1e6, 1);
    return out;
  }
  for (size_t b = 0; b < bins_.size(); ++b)
    if (bins_[b] > 0) {
      const double v = std::clamp(middle_of(b), static_cast<double>(min_), static_cast<double>(max_));
      out.emplace_back(v / 1e6, bins_[b]);
    }
  return out;
}

Percentiles Series::summary() const {
  Percentiles p;
  p.count = count_;
  if (count_ == 0) return p;
  const std::vector<std::pair<double, int64_t>> d = distribution();
  p.p50 = percentile(d, 0.50);
  p.p95 = percentile(d, 0.95);
  p.p99 = percentile(d, 0.99);
  p.max = static_cast<double>(max_) / 1e6;
  p.mean = static_cast<double>(sum_) / static_cast<double>(count_) / 1e6;
  return p;
}

RunStats::RunStats(std::vector<std::string> stage_names)
    : names_(std::move(stage_names)),
      stages_(names_.size()),
      hops_(names_.empty() ? 0 : names_.size() - 1) {}

void RunStats::record(const FramePacket& packet, int64_t written_ns) {
  if (frames_out_++ == 0) first_written_ns_ = written_ns;
  if (recent_written_ns_.size() < kRecentWrites) {
    recent_written_ns_.push_back(written_ns);
  } else {
    recent_written_ns_[recent_next_] = written_ns;
    recent_next_ = (recent_next_ + 1) % kRecentWrites;
  }
  last_capture_ns_ = packet.capture_ns;
  ++by_status_[static_cast<size_t>(packet.status)];
  if (packet.status != PacketStatus::ok && packet.status != PacketStatus::no_person)
    ++frames_failed_;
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
  if (frames_out_ < 2) return 0.0;
  // The writes up to the last capture: all but those among the recent ones that came after it.
  int64_t after = 0, last = first_written_ns_;
  for (int64_t w : recent_written_ns_) {
    if (w > last_capture_ns_)
      ++after;
    else
      last = std::max(last, w);
  }
  const int64_t in_span = frames_out_ - after;
  if (in_span < 2) return fps();
  return last > first_written_ns_ ? static_cast<double>(in_span - 1) * 1e9 / static_cast<double>(last - first_written_ns_)
                                  : 0.0;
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
  std::string failed;
  for (PacketStatus s :
       {PacketStatus::pose_failed, PacketStatus::fit_failed, PacketStatus::render_failed})
    if (frames_with(s)) failed += fmt::format(", {} {}", frames_with(s), packet_status_name(s));
  const int64_t alone = frames_with(PacketStatus::no_person);
  std::string s = fmt::format(
      "frames: {} in, {} out, {} dropped{}{}{} | {:.2f} s, {:.1f} fps\n", frames_in_, frames_out_,
      dropped(), drops.empty() ? "" : " (" + drops.substr(2) + ")",
      alone ? fmt::format(", {} with no person in view", alone) : "",
      frames_failed_ ? fmt::format(", {} failed ({})", frames_failed_, failed.substr(2)) : "",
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
  nlohmann::json statuses = nlohmann::json::object();
  for (size_t i = 1; i < kPacketStatuses; ++i) {
    const auto status = static_cast<PacketStatus>(i);
    statuses[packet_status_name(status)] = frames_with(status);
  }
  j["frames_by_status"] = statuses;  // every status but ok, no_person included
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
