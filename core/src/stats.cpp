#include "roadwork_core/stats.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace roadwork::core {

int LatencyHistogram::bucket(std::int64_t ns) {
  if (ns <= 1) return 0;
  const double l = std::log2(static_cast<double>(ns)) * kSubBuckets;
  return std::min(kBuckets - 1, static_cast<int>(l));
}

double LatencyHistogram::bucket_upper_ns(int b) { return std::exp2(static_cast<double>(b + 1) / kSubBuckets); }

void LatencyHistogram::add(std::int64_t ns) {
  if (ns < 0) ns = 0;
  ++buckets_[bucket(ns)];
  ++count_;
  sum_ns_ += ns;
  max_ns_ = std::max(max_ns_, ns);
}

double LatencyHistogram::quantile_us(double q) const {
  if (!count_) return 0.0;
  const double target = q * static_cast<double>(count_);
  std::uint64_t acc = 0;
  for (int b = 0; b < kBuckets; ++b) {
    acc += buckets_[b];
    if (static_cast<double>(acc) >= target) return std::min(bucket_upper_ns(b), static_cast<double>(max_ns_)) / 1e3;
  }
  return max_us();
}

void LatencyHistogram::merge(const LatencyHistogram& o) {
  for (int b = 0; b < kBuckets; ++b) buckets_[b] += o.buckets_[b];
  count_ += o.count_;
  sum_ns_ += o.sum_ns_;
  max_ns_ = std::max(max_ns_, o.max_ns_);
}

std::vector<std::string> RunStats::queue_warnings() const {
  std::vector<std::string> out;
  for (const auto& n : nodes) {
    if (n.queue_drops == 0) continue;
    out.push_back("node '" + n.name + "' lost " + std::to_string(n.queue_drops) + " packet" +
                  (n.queue_drops == 1 ? "" : "s") + " to its full input queue (" + std::to_string(n.queue_size) + ", " +
                  n.drop_policy + "); `queue: {size: N, drop: block}` on the node in the graph file keeps every packet");
  }
  return out;
}

std::string RunStats::table() const {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-28s %-26s %9s %10s %10s %8s %10s %10s\n", "node", "type", "calls", "in", "out",
                "drops", "mean_us", "p99_us");
  out += line;
  for (const auto& n : nodes) {
    std::snprintf(line, sizeof line, "%-28s %-26s %9llu %10llu %10llu %8llu %10.1f %10.1f\n", n.name.c_str(),
                  n.type.c_str(), static_cast<unsigned long long>(n.calls),
                  static_cast<unsigned long long>(n.packets_in), static_cast<unsigned long long>(n.packets_out),
                  static_cast<unsigned long long>(n.drops), n.latency.mean_us(), n.latency.quantile_us(0.99));
    out += line;
  }
  std::snprintf(line, sizeof line, "%s run: %llu frames, %.1f s sensor time in %.2f s wall (%.1f frames/s)\n",
                mode.c_str(), static_cast<unsigned long long>(frames), sim_s, wall_s,
                wall_s > 0 ? static_cast<double>(frames) / wall_s : 0.0);
  out += line;
  return out;
}

std::string RunStats::json() const {
  nlohmann::json j;
  j["mode"] = mode;
  j["wall_s"] = wall_s;
  j["sim_s"] = sim_s;
  j["frames"] = frames;
  j["frames_per_s"] = wall_s > 0 ? static_cast<double>(frames) / wall_s : 0.0;
  j["nodes"] = nlohmann::json::array();
  for (const auto& n : nodes) {
    j["nodes"].push_back({{"name", n.name},
                          {"type", n.type},
                          {"calls", n.calls},
                          {"packets_in", n.packets_in},
                          {"packets_out", n.packets_out},
                          {"drops", n.drops},
                          {"queue_drops", n.queue_drops},
                          {"mean_us", n.latency.mean_us()},
                          {"p99_us", n.latency.quantile_us(0.99)},
                          {"max_us", n.latency.max_us()}});
  }
  return j.dump(2) + "\n";
}

}  // namespace roadwork::core
