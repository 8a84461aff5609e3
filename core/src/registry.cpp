#include "roadwork_core/registry.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "roadwork_core/search_path.h"
#include "roadwork_core/text.h"

namespace roadwork::core {
namespace {

const std::set<std::string>& known_kinds() {
  static const std::set<std::string> k{kind::kSensor,     kind::kDetector, kind::kProjector,
                                       kind::kMatcher,    kind::kTracker,  kind::kAggregator,
                                       kind::kOutput,     kind::kTransport, kind::kUtility};
  return k;
}

bool in_range(const OptionSpec& o, double v) {
  return (!o.min || v >= *o.min) && (!o.max || v <= *o.max);
}

}  // namespace

Status check_contract(const Contract& c) {
  std::set<std::string> names;
  for (const auto& p : c.inputs()) {
    if (p.name.empty() || p.type.empty()) return Status::invalid("an input port has no name or type");
    if (!names.insert("in:" + p.name).second) return Status::invalid("input port '" + p.name + "' declared twice");
  }
  for (const auto& p : c.outputs()) {
    if (p.name.empty() || p.type.empty()) return Status::invalid("an output port has no name or type");
    if (!names.insert("out:" + p.name).second) return Status::invalid("output port '" + p.name + "' declared twice");
  }
  if (c.is_source() && !c.inputs().empty()) return Status::invalid("a source node cannot have inputs");
  for (const auto& o : c.options()) {
    if (o.name.empty()) return Status::invalid("an option has no name");
    if (!names.insert("opt:" + o.name).second) return Status::invalid("option '" + o.name + "' declared twice");
    const auto& d = o.default_value;
    if (o.required) continue;
    if (o.type == OptionType::kInt && !in_range(o, static_cast<double>(d.i)))
      return Status::invalid("default of option '" + o.name + "' is outside its range");
    if (o.type == OptionType::kDouble && !in_range(o, d.d))
      return Status::invalid("default of option '" + o.name + "' is outside its range");
    if (o.type == OptionType::kString && !o.choices.empty() &&
        std::find(o.choices.begin(), o.choices.end(), d.s) == o.choices.end())
      return Status::invalid("default of option '" + o.name + "' is not one of its choices");
  }
  if (c.queue_size() < 1) return Status::invalid("queue size must be at least 1");
  return Status::ok();
}

std::string Registry::builtin_plugin_dir() {
  const std::string lib = runtime_library_dir();
  return lib.empty() ? std::string() : (std::filesystem::path(lib) / ROADWORK_PLUGIN_SUBDIR).lexically_normal().string();
}

std::vector<std::string> Registry::default_search_path() {
  std::vector<std::string> out;
  if (const char* env = std::getenv("ROADWORK_PLUGIN_PATH")) {
    for (const auto& p : split(env, ':'))
      if (!p.empty()) out.push_back(p);
  }
  for (const auto& p : configured_plugin_dirs()) out.push_back(p);
  const std::string builtin = builtin_plugin_dir();
  if (!builtin.empty()) out.push_back(builtin);
  return out;
}

void Registry::load_default() {
  for (const auto& p : default_search_path()) load_path(p);
}

void Registry::load_path(const std::string& path) {
  namespace fs = std::filesystem;
  searched_.push_back(path);
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) {
    load_library(path);
    return;
  }
  if (!fs::is_directory(path, ec)) {
    rejected_.push_back({path, "search path entry", "no such file or folder"});
    return;
  }
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    if (e.is_regular_file(ec) && ends_with(e.path().filename().string(), ".so")) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) load_library(f);
}

void Registry::load_library(const std::string& file) {
  const std::string canonical = std::filesystem::weakly_canonical(file).string();
  if (std::find(loaded_files_.begin(), loaded_files_.end(), canonical) != loaded_files_.end()) return;
  loaded_files_.push_back(canonical);

  // RTLD_LOCAL keeps plugins' symbols apart; the handle is never closed, so code and static
  // data of a plugin outlive every object it made.
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* err = dlerror();
    rejected_.push_back({file, "library", std::string("dlopen failed: ") + (err ? err : "unknown error")});
    return;
  }
  dlerror();
  void* sym = dlsym(handle, ROADWORK_PLUGIN_ENTRY_SYMBOL);
  if (!sym) {
    rejected_.push_back({file, "library", std::string("no entry point '") + ROADWORK_PLUGIN_ENTRY_SYMBOL +
                                              "' (not a roadwork plugin, or built without ROADWORK_PLUGIN)"});
    return;
  }
  auto entry = reinterpret_cast<roadwork_plugin_entry_fn>(sym);
  const roadwork_plugin_v1* plugin = entry();
  if (!plugin) {
    rejected_.push_back({file, "library", "entry point returned no descriptor"});
    return;
  }
  if (plugin->abi_version != ROADWORK_ABI_VERSION) {
    rejected_.push_back({file, "library",
                         "ABI version " + std::to_string(plugin->abi_version) + ", the runtime needs exactly " +
                             std::to_string(ROADWORK_ABI_VERSION) + " (rebuild the plugin against this SDK)"});
    return;
  }
  if (plugin->api_version > ROADWORK_API_VERSION) {
    rejected_.push_back({file, "library",
                         "built against API version " + std::to_string(plugin->api_version) +
                             ", newer than the runtime's " + std::to_string(ROADWORK_API_VERSION)});
    return;
  }
  const std::string lib_name = plugin->library ? plugin->library : "";
  const std::string lib_version = plugin->library_version ? plugin->library_version : "";
  for (std::uint32_t i = 0; i < plugin->node_type_count; ++i) {
    Status st = add_type(plugin->node_types[i], lib_name, lib_version, file);
    if (!st.is_ok()) {
      const char* n = plugin->node_types[i].name;
      rejected_.push_back({file, std::string("node type '") + (n ? n : "?") + "'", st.message()});
    }
  }
}

Status Registry::add_in_process(const roadwork_node_type_v1& type, const std::string& origin) {
  return add_type(type, origin, ROADWORK_VERSION_STRING, "");
}

Status Registry::add_type(const roadwork_node_type_v1& t, const std::string& lib_name, const std::string& lib_version,
                          const std::string& path) {
  if (!t.name || !*t.name) return Status::invalid("node type without a name");
  if (!t.create || !t.destroy || !t.describe) return Status::invalid("descriptor lacks create/destroy/describe");
  const std::string kind = t.kind ? t.kind : "";
  if (!known_kinds().count(kind)) return Status::invalid("unknown kind '" + kind + "'");
  auto it = types_.find(t.name);
  if (it != types_.end()) {
    const std::string& other = it->second->library_path.empty() ? it->second->library_name : it->second->library_path;
    return Status::invalid(std::string("duplicate node type '") + t.name + "': already provided by " + other +
                           " (the first on the search path wins)");
  }
  auto info = std::make_unique<NodeTypeInfo>();
  info->name = t.name;
  info->kind = kind;
  info->version = t.version && *t.version ? t.version : lib_version;
  info->summary = t.summary ? t.summary : "";
  info->library_name = lib_name;
  info->library_version = lib_version;
  info->library_path = path;
  info->create = t.create;
  info->destroy = t.destroy;
  if (t.describe(&info->contract) != 0) return Status::invalid("describe() failed");
  ROADWORK_RETURN_IF_ERROR(check_contract(info->contract));
  types_.emplace(info->name, std::move(info));
  return Status::ok();
}

const NodeTypeInfo* Registry::find(const std::string& name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : it->second.get();
}

std::vector<const NodeTypeInfo*> Registry::types() const {
  std::vector<const NodeTypeInfo*> out;
  for (const auto& [_, t] : types_) out.push_back(t.get());
  return out;
}

std::vector<std::string> Registry::type_names() const {
  std::vector<std::string> out;
  for (const auto& [n, _] : types_) out.push_back(n);
  return out;
}

}  // namespace roadwork::core
