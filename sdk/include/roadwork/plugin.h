// The plugin boundary: one extern "C" entry point per shared library, returning a versioned table
// of node types. No static-initialiser registration: nothing runs until the loader calls the entry.
//
//   #include <roadwork/plugin.h>
//   class Scale : public roadwork::Node { ... static void contract(roadwork::Contract&); };
//   ROADWORK_PLUGIN("my_plugins", "1.2.0",
//       roadwork::node_type<Scale>("my.scale", roadwork::kind::kUtility, "Multiplies values"))
#pragma once

#include <cstdint>
#include <exception>
#include <new>
#include <string>

#include "roadwork/contract.h"
#include "roadwork/node.h"
#include "roadwork/version.h"

extern "C" {

// One node type. The function pointers live in the plugin library.
typedef struct roadwork_node_type_v1 {
  const char* name;     // unique across all loaded libraries, e.g. "matcher.paper"
  const char* kind;     // see roadwork::kind
  const char* version;  // of this node type
  const char* summary;  // one line
  // Fills a roadwork::Contract* passed as void*; returns 0 on success.
  int (*describe)(void* contract);
  // Returns a new roadwork::Node* as void*, or nullptr if construction failed.
  void* (*create)(void);
  void (*destroy)(void* node);
} roadwork_node_type_v1;

typedef struct roadwork_plugin_v1 {
  std::uint32_t abi_version;  // must equal the runtime's ROADWORK_ABI_VERSION
  std::uint32_t api_version;  // must be <= the runtime's ROADWORK_API_VERSION
  const char* library;        // library name, e.g. "roadwork_sim"
  const char* library_version;
  std::uint32_t node_type_count;
  const roadwork_node_type_v1* node_types;
} roadwork_plugin_v1;

typedef const roadwork_plugin_v1* (*roadwork_plugin_entry_fn)(void);
}

#define ROADWORK_PLUGIN_ENTRY_SYMBOL "roadwork_plugin_entry"

namespace roadwork {

namespace kind {
inline constexpr const char* kSensor = "sensor";
inline constexpr const char* kDetector = "detector";
inline constexpr const char* kProjector = "projector";
inline constexpr const char* kMatcher = "matcher";
inline constexpr const char* kTracker = "tracker";
inline constexpr const char* kAggregator = "aggregator";
inline constexpr const char* kOutput = "output";
inline constexpr const char* kTransport = "transport";
inline constexpr const char* kUtility = "utility";
}  // namespace kind

namespace detail {

inline Status exception_status(const char* where, const char* what) {
  return Status::internal(std::string("exception in ") + where + ": " + what);
}

// Wraps a node so that no exception leaves the plugin library.
template <class T>
class GuardedNode final : public Node {
 public:
  Status open(OpenContext& ctx) override {
    try { return node_.open(ctx); }
    catch (const std::exception& e) { return exception_status("open", e.what()); }
    catch (...) { return exception_status("open", "unknown exception"); }
  }
  Status process(Context& ctx) override {
    try { return node_.process(ctx); }
    catch (const std::exception& e) { return exception_status("process", e.what()); }
    catch (...) { return exception_status("process", "unknown exception"); }
  }
  Status close(Context& ctx) override {
    try { return node_.close(ctx); }
    catch (const std::exception& e) { return exception_status("close", e.what()); }
    catch (...) { return exception_status("close", "unknown exception"); }
  }

 private:
  T node_;
};

template <class T>
int describe_fn(void* contract) {
  try {
    T::contract(*static_cast<Contract*>(contract));
    return 0;
  } catch (...) {
    return 1;
  }
}

template <class T>
void* create_fn() {
  try {
    return static_cast<Node*>(new GuardedNode<T>());
  } catch (...) {
    return nullptr;
  }
}

inline void destroy_fn(void* node) { delete static_cast<Node*>(node); }

}  // namespace detail

// Descriptor for node class T. T needs a default constructor and `static void contract(Contract&)`.
// An empty version means "the library's version".
template <class T>
constexpr roadwork_node_type_v1 node_type(const char* name, const char* kind, const char* summary,
                                          const char* version = "") {
  return roadwork_node_type_v1{name,
                               kind,
                               version,
                               summary,
                               &detail::describe_fn<T>,
                               &detail::create_fn<T>,
                               &detail::destroy_fn};
}

}  // namespace roadwork

#if defined(__GNUC__)
#define ROADWORK_PLUGIN_EXPORT __attribute__((visibility("default")))
#else
#define ROADWORK_PLUGIN_EXPORT
#endif

// Defines the library's entry point. Arguments after the version: roadwork::node_type<...>(...).
#define ROADWORK_PLUGIN(library_name, library_version, ...)                                  \
  extern "C" ROADWORK_PLUGIN_EXPORT const roadwork_plugin_v1* roadwork_plugin_entry(void) { \
    static const roadwork_node_type_v1 types[] = {__VA_ARGS__};                              \
    static const roadwork_plugin_v1 plugin = {                                               \
        ROADWORK_ABI_VERSION,                                                                \
        ROADWORK_API_VERSION,                                                                \
        library_name,                                                                        \
        library_version,                                                                     \
        static_cast<std::uint32_t>(sizeof(types) / sizeof(types[0])),                        \
        types};                                                                              \
    return &plugin;                                                                          \
  }
