// Plugin discovery and the table of known node types.
//
// Libraries are found on the search path (ROADWORK_PLUGIN_PATH, colon-separated folders or
// files, then the plugin folder beside the runtime library), opened with dlopen and never
// closed. A library is accepted only if its entry point answers with the runtime's ABI number
// and an API number no newer than the runtime's. Every rejected candidate is kept with its reason.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <roadwork/contract.h>
#include <roadwork/plugin.h>
#include <roadwork/status.h>

namespace roadwork::core {

struct NodeTypeInfo {
  std::string name;
  std::string kind;
  std::string version;
  std::string summary;
  std::string library_name;
  std::string library_version;
  std::string library_path;  // "" for in-process types
  Contract contract;
  void* (*create)() = nullptr;
  void (*destroy)(void*) = nullptr;
};

struct RejectedCandidate {
  std::string path;    // library file (or "in-process")
  std::string what;    // the library, or "node type 'x'"
  std::string reason;
};

class Registry {
 public:
  Registry() = default;
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  // ROADWORK_PLUGIN_PATH entries, then the runtime's own plugin folder.
  static std::vector<std::string> default_search_path();
  // The folder `<dir of libroadwork_core.so>/roadwork/plugins`.
  static std::string builtin_plugin_dir();

  // Loads every library on the default search path.
  void load_default();
  // A folder (every *.so inside, sorted by name) or a single library file.
  void load_path(const std::string& path);
  void load_library(const std::string& file);
  // Registers a node type compiled into the calling program.
  Status add_in_process(const roadwork_node_type_v1& type, const std::string& origin = "in-process");

  const NodeTypeInfo* find(const std::string& name) const;
  std::vector<const NodeTypeInfo*> types() const;  // sorted by name
  std::vector<std::string> type_names() const;
  const std::vector<RejectedCandidate>& rejected() const { return rejected_; }
  const std::vector<std::string>& searched() const { return searched_; }

 private:
  Status add_type(const roadwork_node_type_v1& t, const std::string& lib_name, const std::string& lib_version,
                  const std::string& path);
  std::map<std::string, std::unique_ptr<NodeTypeInfo>> types_;
  std::vector<RejectedCandidate> rejected_;
  std::vector<std::string> searched_;
  std::vector<std::string> loaded_files_;
};

// Checks a contract for internal consistency (unique names, defaults in range, ...).
Status check_contract(const Contract& c);

}  // namespace roadwork::core
