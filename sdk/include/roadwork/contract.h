// A node type's static contract: its ports with types and input policies, its options schema, and
// its queueing defaults for real-time mode. Filled by the node's static `contract(Contract&)`,
// read by the runtime before any instance exists, printed by `roadwork plugins TYPE`.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "roadwork/options.h"

namespace roadwork {

// How an input takes part in firing its node.
enum class InputPolicy {
  // The node fires once per timestamp at which every `sync` input holds a packet (exact time
  // match). With a single sync input: once per packet. Unmatched older packets are dropped.
  kSync,
  // The node fires for every packet on this input, on its own, whatever the other inputs hold.
  kTrigger,
  // Never fires the node; the node sees the latest packet that arrived before the firing one.
  kSample,
};

inline const char* input_policy_name(InputPolicy p) {
  switch (p) {
    case InputPolicy::kSync: return "sync";
    case InputPolicy::kTrigger: return "trigger";
    case InputPolicy::kSample: return "sample";
  }
  return "?";
}

// What a real-time scheduler does when a node's input queue is full.
enum class DropPolicy {
  kDropOldest,  // discard the oldest queued packet (latest data wins: displays, detectors)
  kDropNewest,  // discard the arriving packet
  kBlock,       // the producer waits (outputs that must never lose data)
};

inline const char* drop_policy_name(DropPolicy p) {
  switch (p) {
    case DropPolicy::kDropOldest: return "drop_oldest";
    case DropPolicy::kDropNewest: return "drop_newest";
    case DropPolicy::kBlock: return "block";
  }
  return "?";
}

struct PortSpec {
  std::string name;   // upper case by convention: IMAGE, DETECTIONS
  std::string type;   // message kType, or kAnyType
  InputPolicy policy = InputPolicy::kSync;  // inputs only
  bool optional = false;  // may be left unconnected
  std::string doc;

  PortSpec& sample() { policy = InputPolicy::kSample; return *this; }
  PortSpec& trigger() { policy = InputPolicy::kTrigger; return *this; }
  PortSpec& sync() { policy = InputPolicy::kSync; return *this; }
  PortSpec& optional_port() { optional = true; return *this; }
  PortSpec& describe(std::string d) { doc = std::move(d); return *this; }
};

class Contract {
 public:
  template <class T>
  PortSpec& input(std::string name) { return input(std::move(name), T::kType); }
  PortSpec& input(std::string name, std::string type) {
    inputs_.push_back(PortSpec{std::move(name), std::move(type), InputPolicy::kSync, false, {}});
    return inputs_.back();
  }
  template <class T>
  PortSpec& output(std::string name) { return output(std::move(name), T::kType); }
  PortSpec& output(std::string name, std::string type) {
    outputs_.push_back(PortSpec{std::move(name), std::move(type), InputPolicy::kSync, true, {}});
    return outputs_.back();
  }

  OptionSpec& option_bool(std::string name, bool def) { return add(std::move(name), OptionValue::of_bool(def)); }
  OptionSpec& option_int(std::string name, std::int64_t def) { return add(std::move(name), OptionValue::of_int(def)); }
  OptionSpec& option_double(std::string name, double def) { return add(std::move(name), OptionValue::of_double(def)); }
  OptionSpec& option_string(std::string name, std::string def) { return add(std::move(name), OptionValue::of_string(std::move(def))); }
  OptionSpec& option_path(std::string name, std::string def = {}) { return add(std::move(name), OptionValue::of_path(std::move(def))); }
  OptionSpec& option_doubles(std::string name, std::vector<double> def) { return add(std::move(name), OptionValue::of_doubles(std::move(def))); }
  OptionSpec& option_strings(std::string name, std::vector<std::string> def) { return add(std::move(name), OptionValue::of_strings(std::move(def))); }

  // A source node has no inputs and is polled by the scheduler; each process() call emits the
  // next packet(s) in timestamp order or calls finish(). `live` sources (hardware, network) are
  // not paced by the scheduler in real-time mode and are not allowed in deterministic mode.
  Contract& source(bool live = false) { source_ = true; live_ = live; return *this; }

  // Real-time queueing defaults; graph files may override them per node. Without this call a
  // node gets 8 packets with drop_oldest (the latest data wins), except an output node
  // (kind::kOutput), which gets 64 with block: a recorder must not lose data silently.
  Contract& queue(int size, DropPolicy policy) {
    queue_size_ = size;
    drop_ = policy;
    queue_declared_ = true;
    return *this;
  }

  const std::vector<PortSpec>& inputs() const { return inputs_; }
  const std::vector<PortSpec>& outputs() const { return outputs_; }
  const std::vector<OptionSpec>& options() const { return options_; }
  bool is_source() const { return source_; }
  bool is_live() const { return live_; }
  int queue_size() const { return queue_size_; }
  DropPolicy drop_policy() const { return drop_; }
  bool queue_declared() const { return queue_declared_; }

  const PortSpec* find_input(const std::string& n) const { return find(inputs_, n); }
  const PortSpec* find_output(const std::string& n) const { return find(outputs_, n); }
  const OptionSpec* find_option(const std::string& n) const {
    for (const auto& o : options_) if (o.name == n) return &o;
    return nullptr;
  }

 private:
  OptionSpec& add(std::string name, OptionValue def) {
    OptionSpec spec;
    spec.name = std::move(name);
    spec.type = def.type;
    spec.default_value = std::move(def);
    options_.push_back(std::move(spec));
    return options_.back();
  }
  static const PortSpec* find(const std::vector<PortSpec>& v, const std::string& n) {
    for (const auto& p : v) if (p.name == n) return &p;
    return nullptr;
  }

  std::vector<PortSpec> inputs_;
  std::vector<PortSpec> outputs_;
  std::vector<OptionSpec> options_;
  bool source_ = false;
  bool live_ = false;
  int queue_size_ = 8;
  DropPolicy drop_ = DropPolicy::kDropOldest;
  bool queue_declared_ = false;
};

}  // namespace roadwork
