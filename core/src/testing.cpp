// The harness behind roadwork/testing.h: the same runtime and scheduler as `roadwork run`.
#include "roadwork/testing.h"

#include <cstdlib>
#include <filesystem>

#include "roadwork_core/option_values.h"
#include "roadwork_core/run_graph.h"

namespace roadwork::testing {
namespace {

// A fresh folder for a runner that was given none (*made true), or the temporary folder itself
// where none can be made (*made false: that one is never removed).
std::string make_temp_dir(bool* made) {
  std::string tmpl = (std::filesystem::temp_directory_path() / "roadwork-test-XXXXXX").string();
  *made = mkdtemp(tmpl.data()) != nullptr;
  return *made ? tmpl : std::filesystem::temp_directory_path().string();
}

// Removes a folder the harness made, unless ROADWORK_KEEP_TEST_OUTPUT is set (to look at what a
// failing test wrote). Folders a test named itself are the test's to keep or remove.
void remove_made_dir(const std::string& dir) {
  if (dir.empty() || std::getenv("ROADWORK_KEEP_TEST_OUTPUT")) return;
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
}

const std::vector<Packet> kEmpty;

}  // namespace

// ------------------------------------------------------------------ NodeRunner
struct NodeRunner::Impl {
  std::string type_name;
  std::unique_ptr<core::Registry> registry;
  const core::NodeTypeInfo* type = nullptr;
  OptionStrings options;
  std::vector<std::pair<std::string, Packet>> pending;
  std::unique_ptr<core::Runtime> rt;
  std::string out_dir;
  bool made_out_dir = false;  // by the harness: removed with the runner
  bool opened = false, done = false;
  Status error;

  Status build() {
    if (!error.is_ok()) return error;
    if (!type) return Status::not_found("node type '" + type_name + "' not found on the plugin path");
    const Contract& c = type->contract;
    core::BuiltGraph g;
    g.file = "<NodeRunner " + type_name + ">";
    core::BuiltNode n;
    n.name = "under_test";
    n.type = type;
    n.input_stream.assign(c.inputs().size(), -1);
    n.back_edge.assign(c.inputs().size(), false);
    n.output_stream.assign(c.outputs().size(), -1);
    for (const auto& p : c.inputs()) n.input_policy.push_back(p.policy);
    n.queue_size = c.queue_size();
    n.drop = c.drop_policy();
    // Inputs: the required ones and those the test feeds.
    for (size_t i = 0; i < c.inputs().size(); ++i) {
      const auto& p = c.inputs()[i];
      bool fed = false;
      for (const auto& [port, _] : pending) fed = fed || port == p.name;
      if (!fed && p.optional) continue;
      g.streams.push_back(core::BuiltStream{"in/" + p.name, p.type, {}, {core::StreamEnd{0, static_cast<int>(i)}}});
      n.input_stream[i] = static_cast<int>(g.streams.size() - 1);
    }
    std::vector<std::string> collect;
    for (size_t o = 0; o < c.outputs().size(); ++o) {
      const auto& p = c.outputs()[o];
      g.streams.push_back(core::BuiltStream{"out/" + p.name, p.type, core::StreamEnd{0, static_cast<int>(o)}, {}});
      n.output_stream[o] = static_cast<int>(g.streams.size() - 1);
      collect.push_back("out/" + p.name);
    }
    for (const auto& [port, _] : pending)
      if (c.find_input(port) == nullptr) return Status::invalid("push to unknown input port '" + port + "' of " + type_name);

    core::Diagnostics diags;
    std::vector<std::pair<std::string, core::RawValue>> given;
    for (const auto& [k, v] : options) {
      std::string err;
      core::RawValue raw = core::parse_cli_value(v, &err);
      if (!err.empty()) return Status::invalid("option " + k + ": " + err);
      given.emplace_back(k, raw);
    }
    n.options = core::resolve_options(c, given, n.name, core::SourceLoc{g.file, 0, 0}, diags);
    if (!diags.empty()) return Status::invalid(diags.to_string());
    g.nodes.push_back(std::move(n));
    g.topo_order = {0};
    if (out_dir.empty()) out_dir = make_temp_dir(&made_out_dir);
    core::RuntimeOptions ro;
    ro.out_dir = out_dir;
    ro.collect = collect;
    ro.log_level = LogLevel::kWarning;
    rt = std::make_unique<core::Runtime>(std::move(g), ro);
    return rt->open();
  }
};

NodeRunner::NodeRunner(const roadwork_node_type_v1& type, const std::string& type_name, const OptionStrings& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->type_name = type_name;
  impl_->options = options;
  impl_->registry = std::make_unique<core::Registry>();
  roadwork_node_type_v1 t = type;
  t.name = impl_->type_name.c_str();
  impl_->error = impl_->registry->add_in_process(t);
  impl_->type = impl_->registry->find(type_name);
}

NodeRunner::NodeRunner(const std::string& registered_type, const OptionStrings& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->type_name = registered_type;
  impl_->options = options;
  impl_->registry = std::make_unique<core::Registry>();
  impl_->registry->load_default();
  impl_->type = impl_->registry->find(registered_type);
}

NodeRunner NodeRunner::from_type(const std::string& type_name, const OptionStrings& options) {
  return NodeRunner(type_name, options);
}

NodeRunner::NodeRunner(NodeRunner&&) noexcept = default;
NodeRunner& NodeRunner::operator=(NodeRunner&&) noexcept = default;
NodeRunner::~NodeRunner() {
  if (!impl_) return;
  if (impl_->rt && impl_->opened && !impl_->done) impl_->rt->close();
  impl_->rt.reset();  // nodes close their files before the folder goes
  if (impl_->made_out_dir) remove_made_dir(impl_->out_dir);
}

NodeRunner& NodeRunner::push(const std::string& port, Packet packet) {
  impl_->pending.emplace_back(port, std::move(packet));
  return *this;
}

NodeRunner& NodeRunner::out_dir(const std::string& dir) {
  impl_->out_dir = dir;
  return *this;
}
const std::string& NodeRunner::out_dir() const { return impl_->out_dir; }

Status NodeRunner::run(bool close) {
  if (impl_->done) return Status::precondition("the node was already closed");
  if (!impl_->opened) {
    Status st = impl_->build();
    if (!st.is_ok()) {
      impl_->done = true;
      return st;
    }
    impl_->opened = true;
  }
  auto& rt = *impl_->rt;
  if (impl_->type->contract.is_source()) {
    // A source runs to its end; the scheduler polls it.
    impl_->done = true;
    return rt.run(core::Mode::kDeterministic);
  }
  const auto& c = impl_->type->contract;
  for (auto& [port, packet] : impl_->pending) {
    const int s = rt.graph().find_stream("in/" + port);
    if (s < 0) return Status::invalid("input port '" + port + "' was not connected when the node opened");
    if (c.find_input(port)->type != kAnyType && packet.type() != c.find_input(port)->type)
      return Status::invalid("pushed a " + std::string(packet.type()) + " packet to " + port + ", which takes " +
                             c.find_input(port)->type);
    rt.inject(s, std::move(packet));
  }
  impl_->pending.clear();
  Status st = rt.drain();
  if (close) {
    impl_->done = true;
    Status cs = rt.close();
    if (st.is_ok()) st = cs;
  }
  return st;
}

const std::vector<Packet>& NodeRunner::outputs(const std::string& port) const {
  if (!impl_->rt) return kEmpty;
  return impl_->rt->collected("out/" + port);
}

// ------------------------------------------------------------------ GraphRunner
struct GraphRunner::Impl {
  std::string file;
  std::vector<core::Override> overrides;
  std::vector<std::string> collect;
  std::string out_dir;
  bool made_out_dir = false;  // by the harness: removed with the runner
  bool realtime = false;
  double speed = 0.0;
  core::RunOutcome outcome;
};

GraphRunner::GraphRunner(const std::string& graph_file) : impl_(std::make_unique<Impl>()) { impl_->file = graph_file; }
GraphRunner::GraphRunner(GraphRunner&&) noexcept = default;
GraphRunner::~GraphRunner() {
  if (impl_ && impl_->made_out_dir) remove_made_dir(impl_->out_dir);
}

GraphRunner& GraphRunner::set(const std::string& node_option, const std::string& value) {
  impl_->overrides.push_back(core::Override{node_option, value});
  return *this;
}
GraphRunner& GraphRunner::collect(const std::string& stream) {
  impl_->collect.push_back(stream);
  return *this;
}
GraphRunner& GraphRunner::out_dir(const std::string& dir) {
  if (impl_->made_out_dir) remove_made_dir(impl_->out_dir);
  impl_->made_out_dir = false;
  impl_->out_dir = dir;
  return *this;
}
const std::string& GraphRunner::out_dir() const { return impl_->out_dir; }
GraphRunner& GraphRunner::realtime(double speed) {
  impl_->realtime = true;
  impl_->speed = speed;
  return *this;
}

Status GraphRunner::run() {
  core::Registry registry;
  registry.load_default();
  if (impl_->out_dir.empty()) impl_->out_dir = make_temp_dir(&impl_->made_out_dir);
  core::RunRequest req;
  req.graph_file = impl_->file;
  req.overrides = impl_->overrides;
  req.out_dir = impl_->out_dir;
  req.collect = impl_->collect;
  req.log_level = LogLevel::kWarning;
  if (impl_->realtime) {
    req.mode = core::Mode::kRealtime;
    req.speed = impl_->speed;
  }
  impl_->outcome = core::run_graph(req, registry);
  for (const auto& s : impl_->collect)
    if (impl_->outcome.diags.empty() && impl_->outcome.collected[s].empty()) {
      // A typo in a stream name would otherwise read as "no packets".
      bool known = false;
      core::LoadedGraph lg = core::load_and_validate(impl_->file, impl_->overrides, registry);
      known = lg.graph.find_stream(s) >= 0;
      if (!known) return Status::invalid("collect: the graph has no stream '" + s + "'");
    }
  if (!impl_->outcome.diags.empty()) return Status::invalid(impl_->outcome.diags.to_string());
  return impl_->outcome.status;
}

std::string GraphRunner::errors() const {
  std::string out = impl_->outcome.diags.to_string();
  if (!impl_->outcome.status.is_ok()) out += impl_->outcome.status.to_string() + "\n";
  return out;
}

std::string GraphRunner::report() const { return impl_->outcome.stats.table(); }

const std::vector<Packet>& GraphRunner::packets(const std::string& stream) const {
  auto it = impl_->outcome.collected.find(stream);
  return it == impl_->outcome.collected.end() ? kEmpty : it->second;
}

}  // namespace roadwork::testing
