// Minimal stand-ins for the runtime's contexts, so a node can be driven without the scheduler:
// one firing at a time with the packets the test hands in.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <roadwork/contract.h>
#include <roadwork/node.h>

namespace roadwork::test {

// Every declared option at its default, then the overrides.
inline Options make_options(void (*contract_fn)(Contract&), const std::map<std::string, OptionValue>& overrides) {
  Contract c;
  contract_fn(c);
  std::map<std::string, OptionValue> values;
  for (const auto& o : c.options()) values[o.name] = o.default_value;
  for (const auto& [k, v] : overrides) values[k] = v;
  return Options(values);
}

class FakeOpenContext final : public OpenContext {
 public:
  explicit FakeOpenContext(Options o) : options_(std::move(o)) {}
  std::string_view node_name() const override { return "detector"; }
  const Options& options() const override { return options_; }
  std::string output_path(std::string_view f) const override { return "/tmp/" + std::string(f); }
  bool connected(std::string_view) const override { return true; }
  void log(LogLevel, std::string_view m) override { logs.emplace_back(m); }
  std::vector<std::string> logs;

 private:
  Options options_;
};

class FakeContext final : public Context {
 public:
  std::string_view node_name() const override { return "detector"; }
  Timestamp timestamp() const override { return now; }
  const Packet* input(std::string_view port) const override {
    auto it = inputs.find(std::string(port));
    return it == inputs.end() ? nullptr : &it->second;
  }
  bool fired(std::string_view port) const override { return std::string(port) == fired_port; }
  void emit(std::string_view port, Packet p) override { emitted[std::string(port)].push_back(std::move(p)); }
  bool connected(std::string_view) const override { return true; }
  void finish() override {}
  bool stop_requested() const override { return false; }
  std::string output_path(std::string_view f) const override { return "/tmp/" + std::string(f); }
  void log(LogLevel, std::string_view m) override { logs.emplace_back(m); }

  Timestamp now = 0;
  std::string fired_port;
  std::map<std::string, Packet> inputs;
  std::map<std::string, std::vector<Packet>> emitted;
  std::vector<std::string> logs;
};

}  // namespace roadwork::test
