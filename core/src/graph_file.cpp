#include "roadwork_core/graph_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <roadwork/parse.h>

#include "roadwork_core/search_path.h"
#include "roadwork_core/text.h"

namespace roadwork::core {
namespace {

constexpr int kMaxSubgraphDepth = 16;

SourceLoc loc_of(const YAML::Node& n, const std::string& file) {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return SourceLoc{file, 0, 0};
  return SourceLoc{file, m.line + 1, m.column + 1};
}

// yaml-cpp -> RawValue, reporting duplicate map keys.
RawValue convert(const YAML::Node& n, const std::string& file, const std::string& base_dir, Diagnostics& diags) {
  RawValue v;
  v.loc = loc_of(n, file);
  v.base_dir = base_dir;
  switch (n.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      v.kind = RawValue::Kind::kNull;
      break;
    case YAML::NodeType::Scalar:
      v.kind = RawValue::Kind::kScalar;
      v.scalar = n.Scalar();
      v.quoted = n.Tag() == "!";
      break;
    case YAML::NodeType::Sequence:
      v.kind = RawValue::Kind::kSequence;
      for (const auto& item : n) v.items.push_back(convert(item, file, base_dir, diags));
      break;
    case YAML::NodeType::Map: {
      v.kind = RawValue::Kind::kMap;
      std::set<std::string> seen;
      for (const auto& kv : n) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
        if (!kv.first.IsScalar()) {
          diags.add(loc_of(kv.first, file), "", "", "map keys must be plain names");
          continue;
        }
        if (!seen.insert(key).second) {
          diags.add(loc_of(kv.first, file), "", key, "key '" + key + "' appears twice in this map");
          continue;
        }
        RawValue child = convert(kv.second, file, base_dir, diags);
        if (child.kind == RawValue::Kind::kNull) child.loc = loc_of(kv.first, file);
        v.entries.emplace_back(key, std::move(child));
      }
      break;
    }
  }
  return v;
}

bool parse_yaml(const std::string& text, const std::string& file, RawValue* out, Diagnostics& diags) {
  try {
    YAML::Node root = YAML::Load(text);
    *out = convert(root, file, parent_dir(file), diags);
    return true;
  } catch (const YAML::Exception& e) {
    SourceLoc loc{file, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.mark.column >= 0 ? e.mark.column + 1 : 0};
    diags.add(loc, "", "", "YAML syntax error: " + e.msg);
    return false;
  }
}

bool read_file(const std::string& file, std::string* text) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  *text = ss.str();
  return true;
}

const RawValue* find_entry(const RawValue& map, const std::string& key) {
  for (const auto& [k, v] : map.entries)
    if (k == key) return &v;
  return nullptr;
}

bool valid_name(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '/' || c == '.')) return false;
  return true;
}

// One file being expanded into the flat node list.
struct Scope {
  std::string file;
  std::string prefix;                            // "" or "outer/"
  std::map<std::string, RawValue> params;        // parameter name -> value
  std::map<std::string, std::string> port_streams;  // subgraph-internal stream -> outer stream
  std::vector<std::string> include_stack;
};

struct OptionOverride {
  std::string node;    // full node name
  std::string option;
  RawValue value;
  SourceLoc loc;       // where the override was written
};

class Expander {
 public:
  Expander(Diagnostics& d) : diags_(d) {}

  GraphSpec spec;
  std::vector<OptionOverride> overrides;

  void expand_file(const RawValue& root, Scope& scope, bool top_level) {
    if (root.kind != RawValue::Kind::kMap) {
      diags_.add(root.loc, "", "", "a graph file is a map with a 'nodes' list");
      return;
    }
    static const std::vector<std::string> top_keys{"description", "parameters", "nodes", "progress", "inputs",
                                                   "outputs"};
    for (const auto& [k, v] : root.entries) {
      if (std::find(top_keys.begin(), top_keys.end(), k) == top_keys.end())
        diags_.add(v.loc, "", k, "unknown top-level key '" + k + "'" + did_you_mean(k, top_keys) +
                                     "; expected description, parameters, nodes, progress (and inputs, outputs in a subgraph)");
    }
    if (top_level) {
      if (const RawValue* d = find_entry(root, "description")) spec.description = d->scalar;
      if (const RawValue* p = find_entry(root, "progress")) spec.progress_stream = p->scalar;
      for (const char* k : {"inputs", "outputs"})
        if (const RawValue* v = find_entry(root, k))
          diags_.add(v->loc, "", k, std::string("'") + k + "' declares subgraph ports; this file is run as a top-level graph");
    }
    const RawValue* nodes = find_entry(root, "nodes");
    if (!nodes) {
      diags_.add(SourceLoc{scope.file, 1, 1}, "", "", "missing 'nodes:' list");
      return;
    }
    if (nodes->kind != RawValue::Kind::kSequence) {
      diags_.add(nodes->loc, "", "nodes", "'nodes' must be a list of node entries ('- name: ...')");
      return;
    }
    for (const auto& n : nodes->items) expand_node(n, scope);
  }

  // Reads `parameters:` of a file into the scope, with given values taking precedence.
  void read_parameters(const RawValue& root, Scope& scope, const std::map<std::string, RawValue>& given,
                       const SourceLoc& given_loc) {
    std::set<std::string> declared;
    if (root.kind == RawValue::Kind::kMap) {
      if (const RawValue* p = find_entry(root, "parameters")) {
        if (p->kind != RawValue::Kind::kMap && p->kind != RawValue::Kind::kNull) {
          diags_.add(p->loc, "", "parameters", "'parameters' must be a map of name: default value");
        } else {
          for (const auto& [k, v] : p->entries) {
            declared.insert(k);
            scope.params[k] = v;
          }
        }
      }
    }
    for (const auto& [k, v] : given) {
      if (!declared.count(k)) {
        std::vector<std::string> names(declared.begin(), declared.end());
        diags_.add(v.loc.file.empty() ? given_loc : v.loc, "", k,
                   "unknown parameter '" + k + "'" + did_you_mean(k, names) +
                       (names.empty() ? std::string(" (this graph declares no parameters)")
                                      : " (declared: " + join(names, ", ") + ")"));
        continue;
      }
      scope.params[k] = v;
    }
  }

 private:
  std::string map_stream(const std::string& s, const Scope& scope) {
    auto it = scope.port_streams.find(s);
    if (it != scope.port_streams.end()) return it->second;
    return scope.prefix + s;
  }

  // $(name) substitution inside a value.
  RawValue substitute(const RawValue& v, const Scope& scope, const std::string& node) {
    if (v.kind == RawValue::Kind::kSequence) {
      RawValue out = v;
      for (auto& item : out.items) item = substitute(item, scope, node);
      return out;
    }
    if (v.kind == RawValue::Kind::kMap) {
      RawValue out = v;
      for (auto& e : out.entries) e.second = substitute(e.second, scope, node);
      return out;
    }
    if (v.kind != RawValue::Kind::kScalar || v.scalar.find("$(") == std::string::npos) return v;
    const std::string& s = v.scalar;
    // Whole value: take the parameter's value as it is (keeps lists, numbers and its folder).
    if (starts_with(s, "$(") && s.back() == ')' && s.find("$(", 2) == std::string::npos) {
      const std::string name = s.substr(2, s.size() - 3);
      auto it = scope.params.find(name);
      if (it == scope.params.end()) {
        unknown_param(name, v.loc, scope, node);
        return v;
      }
      RawValue out = it->second;
      out.loc = v.loc;
      return out;
    }
    RawValue out = v;
    out.scalar.clear();
    out.quoted = true;
    size_t pos = 0;
    while (pos < s.size()) {
      const size_t open = s.find("$(", pos);
      if (open == std::string::npos) {
        out.scalar += s.substr(pos);
        break;
      }
      const size_t close = s.find(')', open);
      if (close == std::string::npos) {
        diags_.add(v.loc, node, "", "unterminated '$(' in '" + s + "'");
        return v;
      }
      out.scalar += s.substr(pos, open - pos);
      const std::string name = s.substr(open + 2, close - open - 2);
      auto it = scope.params.find(name);
      if (it == scope.params.end()) {
        unknown_param(name, v.loc, scope, node);
      } else if (it->second.kind != RawValue::Kind::kScalar) {
        diags_.add(v.loc, node, "", "parameter '" + name + "' is not a single value and cannot be embedded in text");
      } else {
        out.scalar += it->second.scalar;
      }
      pos = close + 1;
    }
    return out;
  }

  void unknown_param(const std::string& name, const SourceLoc& loc, const Scope& scope, const std::string& node) {
    std::vector<std::string> names;
    for (const auto& [k, _] : scope.params) names.push_back(k);
    diags_.add(loc, node, "", "unknown parameter '$(" + name + ")'" + did_you_mean(name, names) +
                                  "; declare it under 'parameters:'");
  }

  void expand_node(const RawValue& n, Scope& scope) {
    if (n.kind != RawValue::Kind::kMap) {
      diags_.add(n.loc, "", "", "a node entry is a map with at least 'name' and 'type'");
      return;
    }
    static const std::vector<std::string> node_keys{"name",    "type",   "subgraph", "options",
                                                    "inputs",  "outputs", "queue",   "description"};
    const RawValue* name_v = find_entry(n, "name");
    std::string local_name = name_v ? name_v->scalar : "";
    for (const auto& [k, v] : n.entries)
      if (std::find(node_keys.begin(), node_keys.end(), k) == node_keys.end())
        diags_.add(v.loc, local_name, k, "unknown key '" + k + "'" + did_you_mean(k, node_keys) +
                                             "; a node has name, type or subgraph, options, inputs, outputs, queue");
    if (!name_v || name_v->kind != RawValue::Kind::kScalar || local_name.empty()) {
      diags_.add(n.loc, "", "name", "node without a 'name' (every node needs a unique name)");
      local_name = "<unnamed@" + std::to_string(n.loc.line) + ">";
    } else if (!valid_name(local_name) || local_name.find('/') != std::string::npos ||
               local_name.find('.') != std::string::npos) {
      diags_.add(name_v->loc, local_name, "name",
                 "node names use letters, digits, '_' and '-' (no '/' or '.', which address subgraph nodes and options)");
    }
    const std::string full_name = scope.prefix + local_name;
    const RawValue* type_v = find_entry(n, "type");
    const RawValue* sub_v = find_entry(n, "subgraph");
    if (type_v && sub_v) {
      diags_.add(n.loc, full_name, "", "a node has either 'type' or 'subgraph', not both");
      return;
    }
    if (!type_v && !sub_v) {
      diags_.add(n.loc, full_name, "type", "node without a 'type' (a plugin node type) or 'subgraph' (a file)");
      return;
    }

    // inputs / outputs
    std::vector<std::pair<std::string, InputBinding>> inputs;
    std::vector<std::pair<std::string, OutputBinding>> outputs;
    if (const RawValue* in = find_entry(n, "inputs")) {
      if (in->kind != RawValue::Kind::kMap) {
        diags_.add(in->loc, full_name, "inputs", "'inputs' maps PORT: stream");
      } else {
        for (const auto& [port, b] : in->entries) {
          InputBinding ib;
          ib.loc = b.loc;
          if (b.kind == RawValue::Kind::kScalar) {
            ib.stream = b.scalar;
          } else if (b.kind == RawValue::Kind::kMap) {
            for (const auto& [k, v] : b.entries) {
              if (k == "stream") {
                ib.stream = v.scalar;
              } else if (k == "policy") {
                if (v.scalar == "sync") ib.policy = InputPolicy::kSync;
                else if (v.scalar == "trigger") ib.policy = InputPolicy::kTrigger;
                else if (v.scalar == "sample") ib.policy = InputPolicy::kSample;
                else diags_.add(v.loc, full_name, port, "policy '" + v.scalar + "' is not one of sync, trigger, sample");
              } else if (k == "back_edge") {
                ib.back_edge = v.scalar == "true";
              } else {
                diags_.add(v.loc, full_name, port, "unknown key '" + k + "'; an input binding has stream, policy, back_edge");
              }
            }
          } else {
            diags_.add(b.loc, full_name, port, "an input binding is a stream name or {stream, policy, back_edge}");
            continue;
          }
          if (!valid_name(ib.stream)) {
            diags_.add(b.loc, full_name, port, "stream name '" + ib.stream + "' is empty or has characters other than letters, digits, '_', '-', '/', '.'");
            continue;
          }
          inputs.emplace_back(port, ib);
        }
      }
    }
    if (const RawValue* out = find_entry(n, "outputs")) {
      if (out->kind != RawValue::Kind::kMap) {
        diags_.add(out->loc, full_name, "outputs", "'outputs' maps PORT: stream");
      } else {
        for (const auto& [port, b] : out->entries) {
          if (b.kind != RawValue::Kind::kScalar || !valid_name(b.scalar)) {
            diags_.add(b.loc, full_name, port, "an output binding is a stream name");
            continue;
          }
          outputs.emplace_back(port, OutputBinding{b.scalar, b.loc});
        }
      }
    }
    const RawValue* options = find_entry(n, "options");
    if (options && options->kind != RawValue::Kind::kMap && options->kind != RawValue::Kind::kNull) {
      diags_.add(options->loc, full_name, "options", "'options' is a map of option: value");
      options = nullptr;
    }

    if (sub_v) {
      expand_subgraph(n, substitute(*sub_v, scope, full_name), full_name, scope, inputs, outputs, options);
      return;
    }

    NodeSpec spec_node;
    spec_node.name = full_name;
    spec_node.type = substitute(*type_v, scope, full_name).scalar;  // `type: $(detector)` picks a backend
    spec_node.loc = n.loc;
    spec_node.type_loc = type_v->loc;
    if (options)
      for (const auto& [k, v] : options->entries) spec_node.options.emplace_back(k, substitute(v, scope, full_name));
    for (auto& [port, b] : inputs) {
      b.stream = map_stream(b.stream, scope);
      spec_node.inputs.emplace_back(port, b);
    }
    for (auto& [port, b] : outputs) {
      b.stream = map_stream(b.stream, scope);
      spec_node.outputs.emplace_back(port, b);
    }
    if (const RawValue* q = find_entry(n, "queue")) {
      spec_node.queue.loc = q->loc;
      if (q->kind != RawValue::Kind::kMap) {
        diags_.add(q->loc, full_name, "queue", "'queue' is {size: N, drop: drop_oldest|drop_newest|block}");
      } else {
        for (const auto& [k, v] : q->entries) {
          if (k == "size") {
            long long s = 0;
            if (v.kind == RawValue::Kind::kScalar && parse_integer(v.scalar, &s) && s >= 1 && s <= 1'000'000)
              spec_node.queue.size = static_cast<int>(s);
            else
              diags_.add(v.loc, full_name, "queue.size", "queue size must be an integer from 1 to 1000000, got '" + v.scalar + "'");
          } else if (k == "drop") {
            if (v.scalar == "drop_oldest") spec_node.queue.drop = DropPolicy::kDropOldest;
            else if (v.scalar == "drop_newest") spec_node.queue.drop = DropPolicy::kDropNewest;
            else if (v.scalar == "block") spec_node.queue.drop = DropPolicy::kBlock;
            else diags_.add(v.loc, full_name, "queue.drop", "drop policy '" + v.scalar + "' is not one of drop_oldest, drop_newest, block");
          } else {
            diags_.add(v.loc, full_name, "queue", "unknown key '" + k + "'; expected size, drop");
          }
        }
      }
    }
    spec.nodes.push_back(std::move(spec_node));
  }

  void expand_subgraph(const RawValue& n, const RawValue& sub_v, const std::string& full_name, Scope& scope,
                       const std::vector<std::pair<std::string, InputBinding>>& inputs,
                       const std::vector<std::pair<std::string, OutputBinding>>& outputs, const RawValue* options) {
    // Relative to the file that wrote the path (a $(parameter) may come from elsewhere).
    std::vector<std::string> looked;
    const std::string file =
        resolve_graph_path(sub_v.scalar, sub_v.base_dir.empty() ? parent_dir(scope.file) : sub_v.base_dir, &looked);
    if (!file_exists(file)) {
      diags_.add(sub_v.loc, full_name, "subgraph",
                 "subgraph file '" + sub_v.scalar + "' not found (looked for " + join(looked, ", ") + ")");
      return;
    }
    if (std::find(scope.include_stack.begin(), scope.include_stack.end(), file) != scope.include_stack.end() ||
        scope.include_stack.size() >= kMaxSubgraphDepth) {
      diags_.add(sub_v.loc, full_name, "subgraph", "subgraph '" + sub_v.scalar + "' includes itself");
      return;
    }
    std::string text;
    if (!read_file(file, &text)) {
      diags_.add(sub_v.loc, full_name, "subgraph", "cannot read subgraph file " + file);
      return;
    }
    RawValue root;
    if (!parse_yaml(text, file, &root, diags_)) return;

    Scope inner;
    inner.file = file;
    inner.prefix = full_name + "/";
    inner.include_stack = scope.include_stack;
    inner.include_stack.push_back(file);

    // Options without a dot set subgraph parameters; "inner.option" overrides an inner option.
    std::map<std::string, RawValue> given;
    if (options) {
      for (const auto& [k, v] : options->entries) {
        RawValue val = substitute(v, scope, full_name);
        const size_t dot = k.rfind('.');
        if (dot == std::string::npos) {
          given[k] = val;
        } else {
          overrides.push_back(OptionOverride{inner.prefix + k.substr(0, dot), k.substr(dot + 1), val, v.loc});
        }
      }
    }
    read_parameters(root, inner, given, n.loc);

    // Ports of the subgraph: PORT: internal stream.
    auto read_ports = [&](const char* key, std::map<std::string, std::string>* ports) {
      if (root.kind != RawValue::Kind::kMap) return;
      const RawValue* p = find_entry(root, key);
      if (!p) return;
      if (p->kind != RawValue::Kind::kMap) {
        diags_.add(p->loc, "", key, std::string("'") + key + "' maps PORT: internal stream");
        return;
      }
      for (const auto& [port, s] : p->entries) (*ports)[port] = s.scalar;
    };
    std::map<std::string, std::string> in_ports, out_ports;
    read_ports("inputs", &in_ports);
    read_ports("outputs", &out_ports);
    auto port_names = [](const std::map<std::string, std::string>& m) {
      std::vector<std::string> v;
      for (const auto& [k, _] : m) v.push_back(k);
      return v;
    };
    for (const auto& [port, b] : inputs) {
      auto it = in_ports.find(port);
      if (it == in_ports.end()) {
        diags_.add(b.loc, full_name, port, "subgraph " + sub_v.scalar + " has no input port '" + port + "'" +
                                               did_you_mean(port, port_names(in_ports)));
        continue;
      }
      inner.port_streams[it->second] = map_stream(b.stream, scope);
    }
    for (const auto& [port, b] : outputs) {
      auto it = out_ports.find(port);
      if (it == out_ports.end()) {
        diags_.add(b.loc, full_name, port, "subgraph " + sub_v.scalar + " has no output port '" + port + "'" +
                                               did_you_mean(port, port_names(out_ports)));
        continue;
      }
      inner.port_streams[it->second] = map_stream(b.stream, scope);
    }
    expand_file(root, inner, false);
  }

  Diagnostics& diags_;
};

RawValue cli_raw(const std::string& text, std::string* error) {
  RawValue v;
  Diagnostics d;
  try {
    YAML::Node n = YAML::Load(text);
    v = convert(n, "<command line>", current_dir(), d);
    if (!d.empty()) *error = d.items()[0].message;
  } catch (const YAML::Exception& e) {
    *error = e.msg;
  }
  if (v.kind == RawValue::Kind::kNull) {
    v.kind = RawValue::Kind::kScalar;
    v.scalar = text;
  }
  v.base_dir = current_dir();
  v.loc = SourceLoc{"<command line>", 0, 0};
  return v;
}

GraphSpec load(const std::string& text, const std::string& file, const std::vector<Override>& overrides,
               Diagnostics& diags) {
  Expander ex(diags);
  ex.spec.file = file;
  RawValue root;
  if (!parse_yaml(text, file, &root, diags)) return ex.spec;

  Scope top;
  top.file = file;
  std::map<std::string, RawValue> given;
  std::vector<Override> node_overrides;
  for (const auto& o : overrides) {
    const size_t dot = o.key.rfind('.');
    if (dot == std::string::npos) {
      std::string err;
      RawValue v = cli_raw(o.value, &err);
      if (!err.empty()) diags.add(SourceLoc{"<command line>", 0, 0}, "", o.key, "--set " + o.key + ": " + err);
      given[o.key] = v;
    } else {
      node_overrides.push_back(o);
    }
  }
  ex.read_parameters(root, top, given, SourceLoc{"<command line>", 0, 0});
  ex.expand_file(root, top, true);

  auto apply = [&](const std::string& node, const std::string& option, const RawValue& value, const SourceLoc& loc,
                   const std::string& what) {
    for (auto& n : ex.spec.nodes) {
      if (n.name != node) continue;
      auto it = std::find_if(n.options.begin(), n.options.end(), [&](const auto& kv) { return kv.first == option; });
      if (it != n.options.end()) it->second = value;
      else n.options.emplace_back(option, value);
      return;
    }
    std::vector<std::string> names;
    for (const auto& n : ex.spec.nodes) names.push_back(n.name);
    diags.add(loc, "", what, what + ": no node named '" + node + "'" + did_you_mean(node, names));
  };
  for (const auto& o : ex.overrides) apply(o.node, o.option, o.value, o.loc, o.node + "." + o.option);
  for (const auto& o : node_overrides) {
    const size_t dot = o.key.rfind('.');
    std::string err;
    RawValue v = cli_raw(o.value, &err);
    if (!err.empty()) {
      diags.add(SourceLoc{"<command line>", 0, 0}, "", o.key, "--set " + o.key + ": " + err);
      continue;
    }
    apply(o.key.substr(0, dot), o.key.substr(dot + 1), v, SourceLoc{"<command line>", 0, 0}, "--set " + o.key);
  }
  return ex.spec;
}

}  // namespace

std::string RawValue::to_string() const {
  switch (kind) {
    case Kind::kNull: return "null";
    case Kind::kScalar: return scalar;
    case Kind::kSequence: {
      std::string out = "[";
      for (size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i].to_string();
      return out + "]";
    }
    case Kind::kMap: {
      std::string out = "{";
      for (size_t i = 0; i < entries.size(); ++i) out += (i ? ", " : "") + entries[i].first + ": " + entries[i].second.to_string();
      return out + "}";
    }
  }
  return "";
}

RawValue parse_cli_value(const std::string& text, std::string* error) { return cli_raw(text, error); }

GraphSpec load_graph_file(const std::string& file, const std::vector<Override>& overrides, Diagnostics& diags) {
  const std::string abs = absolute_path(file, current_dir());
  std::string text;
  if (!read_file(abs, &text)) {
    diags.add(SourceLoc{file, 0, 0}, "", "", "cannot read graph file (no such file or not readable)");
    GraphSpec g;
    g.file = abs;
    return g;
  }
  return load(text, abs, overrides, diags);
}

GraphSpec load_graph_text(const std::string& text, const std::string& virtual_file,
                          const std::vector<Override>& overrides, Diagnostics& diags) {
  return load(text, absolute_path(virtual_file, current_dir()), overrides, diags);
}

}  // namespace roadwork::core
