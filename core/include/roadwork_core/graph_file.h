// Graph files: YAML -> a flat list of node specs with their places in the source files.
//
// This stage knows nothing of plugins: it reads the file, expands subgraphs, substitutes
// $(parameters) and applies --set overrides. graph_builder.h checks the result against the
// registry. Both stages collect every problem instead of stopping at the first.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <roadwork/contract.h>

#include "roadwork_core/diagnostics.h"

namespace roadwork::core {

// A YAML value kept independent of yaml-cpp, with its place.
struct RawValue {
  enum class Kind { kNull, kScalar, kSequence, kMap };
  Kind kind = Kind::kNull;
  std::string scalar;
  bool quoted = false;  // the scalar was written in quotes (never a number/bool)
  std::vector<RawValue> items;
  std::vector<std::pair<std::string, RawValue>> entries;
  SourceLoc loc;
  std::string base_dir;  // folder relative paths in this value resolve against

  std::string to_string() const;  // YAML-ish, for messages
};

// Parses a value written on the command line (`--set k=v`): YAML scalar or flow list.
RawValue parse_cli_value(const std::string& text, std::string* error);

struct InputBinding {
  std::string stream;
  std::optional<InputPolicy> policy;  // override of the contract's policy
  bool back_edge = false;             // allowed to close a cycle
  SourceLoc loc;
};

struct OutputBinding {
  std::string stream;
  SourceLoc loc;
};

struct QueueSpec {
  std::optional<int> size;
  std::optional<DropPolicy> drop;
  SourceLoc loc;
};

struct NodeSpec {
  std::string name;   // full name, subgraph prefixes included ("fusion/matcher")
  std::string type;
  SourceLoc loc;      // the node's entry
  SourceLoc type_loc;
  std::vector<std::pair<std::string, RawValue>> options;  // in file order, overrides replace
  std::vector<std::pair<std::string, InputBinding>> inputs;
  std::vector<std::pair<std::string, OutputBinding>> outputs;
  QueueSpec queue;
};

struct GraphSpec {
  std::string file;  // absolute path of the top-level file
  std::string description;
  std::string progress_stream;  // stream counted as "frames" in progress lines ("" = automatic)
  std::vector<NodeSpec> nodes;
};

struct Override {
  std::string key;    // "node.option" or "parameter"
  std::string value;  // as typed
};

// Reads `file`, expands subgraphs and parameters, applies overrides. Problems go to `diags`;
// the returned spec holds whatever could be read.
GraphSpec load_graph_file(const std::string& file, const std::vector<Override>& overrides, Diagnostics& diags);

// Same from a string (tests); `virtual_file` names it in diagnostics, relative paths resolve
// against its folder.
GraphSpec load_graph_text(const std::string& text, const std::string& virtual_file,
                          const std::vector<Override>& overrides, Diagnostics& diags);

}  // namespace roadwork::core
