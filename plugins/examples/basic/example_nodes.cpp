// Minimal example nodes: the smallest complete plugin, used by the docs and the core tests.
//   example.counter  source: emits 0, 1, 2, ... at a fixed rate
//   example.scale    multiplies each value by `gain`, adds the latest OFFSET sample if wired
//   example.sum      sync-joins two streams and adds them
//   example.record   writes every value to a text file in the output folder, flushed at close
//   example.fault    returns an error or throws on the n-th packet, optionally slowly (failure-path tests)
#include <chrono>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>

#include <roadwork/plugin.h>

#include "scalar.h"

namespace {

using roadwork::Context;
using roadwork::Contract;
using roadwork::OpenContext;
using roadwork::Status;
using roadwork_examples::Scalar;

class Counter : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.source();
    c.output<Scalar>("OUT").describe("0, 1, 2, ... one value per period");
    c.option_int("count", 10).at_least(0).describe("number of values to emit");
    c.option_double("rate_hz", 10.0).range(1e-3, 1e6).describe("values per second of sensor time");
    c.option_double("start_s", 0.0).at_least(0).describe("timestamp of the first value (s)");
  }
  Status open(OpenContext& ctx) override {
    count_ = ctx.options().get_int("count");
    period_ = 1.0 / ctx.options().get_double("rate_hz");
    start_ = ctx.options().get_double("start_s");
    return Status::ok();
  }
  Status process(Context& ctx) override {
    if (next_ >= count_) {
      ctx.finish();
      return Status::ok();
    }
    ctx.emit("OUT", roadwork::from_seconds(start_ + next_ * period_), Scalar{static_cast<double>(next_)});
    ++next_;
    return Status::ok();
  }

 private:
  std::int64_t count_ = 0, next_ = 0;
  double period_ = 0.1, start_ = 0.0;
};

class Scale : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<Scalar>("IN").describe("values to scale");
    c.input<Scalar>("OFFSET").sample().optional_port().describe("latest value is added, if wired");
    c.output<Scalar>("OUT").describe("gain * IN + OFFSET");
    c.option_double("gain", 1.0).describe("multiplier");
  }
  Status open(OpenContext& ctx) override {
    gain_ = ctx.options().get_double("gain");
    return Status::ok();
  }
  Status process(Context& ctx) override {
    const Scalar* in = ctx.get<Scalar>("IN");
    if (!in) return Status::precondition("no input value", "IN");
    const Scalar* offset = ctx.get<Scalar>("OFFSET");
    ctx.emit("OUT", ctx.timestamp(), Scalar{gain_ * in->value + (offset ? offset->value : 0.0)});
    return Status::ok();
  }

 private:
  double gain_ = 1.0;
};

class Sum : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<Scalar>("A");
    c.input<Scalar>("B");
    c.output<Scalar>("OUT").describe("A + B for each timestamp both carry");
  }
  Status process(Context& ctx) override {
    ctx.emit("OUT", ctx.timestamp(), Scalar{ctx.get<Scalar>("A")->value + ctx.get<Scalar>("B")->value});
    return Status::ok();
  }
};

class Record : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<Scalar>("IN");
    c.option_string("file", "values.txt").describe("output file, relative to the run's output folder");
    c.queue(64, roadwork::DropPolicy::kBlock);
  }
  Status open(OpenContext& ctx) override {
    path_ = ctx.output_path(ctx.options().get_string("file"));
    out_.open(path_);
    if (!out_) return Status::not_found("cannot write " + path_);
    return Status::ok();
  }
  Status process(Context& ctx) override {
    out_ << ctx.timestamp() << ' ' << ctx.get<Scalar>("IN")->value << '\n';
    return Status::ok();
  }
  Status close(Context&) override {
    out_ << "# closed\n";
    out_.flush();
    return out_ ? Status::ok() : Status::internal("write failed: " + path_);
  }

 private:
  std::string path_;
  std::ofstream out_;
};

class Fault : public roadwork::Node {
 public:
  static void contract(Contract& c) {
    c.input<Scalar>("IN");
    c.output<Scalar>("OUT").describe("IN passed through until the fault");
    c.option_int("at", 3).at_least(0).describe("index of the packet that fails");
    c.option_string("mode", "error").one_of({"error", "throw"}).describe("return an error or throw");
    c.option_int("delay_ms", 0).range(0, 10000).describe("sleep this long in every call: a slow node (tests)");
  }
  Status open(OpenContext& ctx) override {
    at_ = ctx.options().get_int("at");
    mode_ = ctx.options().get_string("mode");
    delay_ms_ = ctx.options().get_int("delay_ms");
    return Status::ok();
  }
  Status process(Context& ctx) override {
    if (delay_ms_ > 0) std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms_));
    if (seen_++ == at_) {
      if (mode_ == "throw") throw std::runtime_error("deliberate failure at packet " + std::to_string(at_));
      return Status::internal("deliberate failure at packet " + std::to_string(at_), "IN");
    }
    ctx.emit("OUT", *ctx.input("IN"));
    return Status::ok();
  }

 private:
  std::int64_t at_ = 0, seen_ = 0, delay_ms_ = 0;
  std::string mode_;
};

}  // namespace

ROADWORK_PLUGIN("roadwork_examples", "1.0.0",
                roadwork::node_type<Counter>("example.counter", roadwork::kind::kSensor, "Emits 0, 1, 2, ... at a fixed rate"),
                roadwork::node_type<Scale>("example.scale", roadwork::kind::kUtility, "Multiplies values by a gain"),
                roadwork::node_type<Sum>("example.sum", roadwork::kind::kUtility, "Adds two time-aligned streams"),
                roadwork::node_type<Record>("example.record", roadwork::kind::kOutput, "Writes values to a text file"),
                roadwork::node_type<Fault>("example.fault", roadwork::kind::kUtility, "Fails on purpose (tests)"))
