// Per-node run statistics with constant memory: a log-bucketed latency histogram (about 4%
// resolution) instead of a list of samples, so a two-hour drive costs the same as a minute.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace roadwork::core {

class LatencyHistogram {
 public:
  void add(std::int64_t ns);
  std::uint64_t count() const { return count_; }
  double mean_us() const { return count_ ? static_cast<double>(sum_ns_) / count_ / 1e3 : 0.0; }
  double max_us() const { return static_cast<double>(max_ns_) / 1e3; }
  // Upper edge of the bucket holding the q-quantile (0 < q <= 1), in microseconds.
  double quantile_us(double q) const;
  void merge(const LatencyHistogram& o);

 private:
  static constexpr int kSubBuckets = 16;  // per power of two
  static constexpr int kBuckets = 64 * kSubBuckets;
  static int bucket(std::int64_t ns);
  static double bucket_upper_ns(int b);
  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  std::int64_t sum_ns_ = 0;
  std::int64_t max_ns_ = 0;
};

struct NodeStats {
  std::string name;
  std::string type;
  std::uint64_t calls = 0;        // process() calls
  std::uint64_t packets_in = 0;   // packets delivered to the node's inputs
  std::uint64_t packets_out = 0;  // packets emitted
  std::uint64_t drops = 0;        // packets discarded: full queue or unmatched sync inputs
  std::uint64_t queue_drops = 0;  // of those, discarded by a full queue (real-time mode)
  int queue_size = 0;             // the node's queue as the graph set it
  std::string drop_policy;
  LatencyHistogram latency;       // of process()
};

struct RunStats {
  std::string mode;
  double wall_s = 0.0;
  double sim_s = 0.0;
  std::uint64_t frames = 0;  // packets on the progress stream
  std::vector<NodeStats> nodes;

  std::string table() const;  // human table
  std::string json() const;   // stats.json content
  // One warning line per node that lost packets to a full queue, saying how to keep them.
  std::vector<std::string> queue_warnings() const;
};

}  // namespace roadwork::core
