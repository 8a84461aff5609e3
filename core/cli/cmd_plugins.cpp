#include <nlohmann/json.hpp>

#include <cstdio>
#include <set>

#include "cli.h"
#include "roadwork_core/registry.h"
#include "roadwork_core/text.h"

namespace roadwork::cli {
namespace {

void usage(FILE* f) {
  std::fprintf(f,
               "usage: roadwork plugins [TYPE] [--json]\n"
               "\n"
               "Without TYPE: every node type on the plugin path, then every library that was rejected\n"
               "and why. With TYPE: its ports (types, input policies), options (type, default, range,\n"
               "doc) and queue defaults. --json prints the same as JSON.\n"
               "Plugin path: $ROADWORK_PLUGIN_PATH (colon-separated), then the built-in plugin folder.\n");
}

std::string range_of(const OptionSpec& o) {
  std::string r;
  if (o.min && o.max) r = OptionValue::number_text(*o.min) + " to " + OptionValue::number_text(*o.max);
  else if (o.min) r = ">= " + OptionValue::number_text(*o.min);
  else if (o.max) r = "<= " + OptionValue::number_text(*o.max);
  if (!o.choices.empty()) r = "one of " + core::join(o.choices, "|");
  if (o.must_exist) r += (r.empty() ? "" : ", ") + std::string("must exist");
  return r;
}

nlohmann::json type_json(const core::NodeTypeInfo& t) {
  nlohmann::json j{{"name", t.name}, {"kind", t.kind}, {"version", t.version}, {"summary", t.summary},
                   {"library", t.library_name}, {"library_version", t.library_version}, {"path", t.library_path}};
  const Contract& c = t.contract;
  j["source"] = c.is_source();
  j["live"] = c.is_live();
  j["inputs"] = nlohmann::json::array();
  for (const auto& p : c.inputs())
    j["inputs"].push_back({{"name", p.name}, {"type", p.type}, {"policy", input_policy_name(p.policy)},
                           {"optional", p.optional}, {"doc", p.doc}});
  j["outputs"] = nlohmann::json::array();
  for (const auto& p : c.outputs()) j["outputs"].push_back({{"name", p.name}, {"type", p.type}, {"doc", p.doc}});
  j["options"] = nlohmann::json::array();
  for (const auto& o : c.options()) {
    nlohmann::json oj{{"name", o.name}, {"type", option_type_name(o.type)}, {"required", o.required}, {"doc", o.doc}};
    if (!o.required) oj["default"] = o.default_value.to_string();
    if (o.min) oj["min"] = *o.min;
    if (o.max) oj["max"] = *o.max;
    if (!o.choices.empty()) oj["choices"] = o.choices;
    oj["must_exist"] = o.must_exist;
    j["options"].push_back(oj);
  }
  j["queue"] = {{"size", c.queue_size()}, {"drop", drop_policy_name(c.drop_policy())}};
  return j;
}

void describe(const core::NodeTypeInfo& t) {
  const Contract& c = t.contract;
  std::printf("%s - %s\n", t.name.c_str(), t.summary.c_str());
  std::printf("  kind: %s   version: %s%s\n", t.kind.c_str(), t.version.c_str(),
              c.is_source() ? (c.is_live() ? "   live source" : "   source") : "");
  std::printf("  library: %s %s (%s)\n\n", t.library_name.c_str(), t.library_version.c_str(),
              t.library_path.empty() ? "in-process" : t.library_path.c_str());
  std::printf("Inputs:%s\n", c.inputs().empty() ? " none" : "");
  for (const auto& p : c.inputs())
    std::printf("  %-12s %-18s %-8s %s%s\n", p.name.c_str(), p.type.c_str(), input_policy_name(p.policy),
                p.optional ? "(optional) " : "", p.doc.c_str());
  std::printf("Outputs:%s\n", c.outputs().empty() ? " none" : "");
  for (const auto& p : c.outputs()) std::printf("  %-12s %-18s %s\n", p.name.c_str(), p.type.c_str(), p.doc.c_str());
  std::printf("Options:%s\n", c.options().empty() ? " none" : "");
  for (const auto& o : c.options()) {
    const std::string def = o.required ? "required" : "default " + o.default_value.to_string();
    const std::string range = range_of(o);
    std::printf("  %-24s %-16s %-22s %s%s\n", o.name.c_str(), option_type_name(o.type), def.c_str(), o.doc.c_str(),
                range.empty() ? "" : ("  [" + range + "]").c_str());
  }
  if (!c.is_source())
    std::printf("Queue (real-time mode): %d packets per input, %s when full\n", c.queue_size(),
                drop_policy_name(c.drop_policy()));
}

}  // namespace

int cmd_plugins(const Args& args) {
  if (wants_help(args)) {
    usage(stdout);
    return 0;
  }
  bool json = false;
  std::string type;
  for (const auto& a : args) {
    if (a == "--json") json = true;
    else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "roadwork plugins: unknown option '%s'\n", a.c_str());
      return 2;
    } else type = a;
  }
  core::Registry registry;
  registry.load_default();
  if (!type.empty()) {
    const core::NodeTypeInfo* t = registry.find(type);
    if (!t) {
      std::fprintf(stderr, "roadwork plugins: no node type '%s'%s\n", type.c_str(),
                   core::did_you_mean(type, registry.type_names()).c_str());
      return 2;
    }
    if (json) std::printf("%s\n", type_json(*t).dump(2).c_str());
    else describe(*t);
    return 0;
  }
  if (json) {
    nlohmann::json j;
    j["search_path"] = registry.searched();
    j["types"] = nlohmann::json::array();
    for (const auto* t : registry.types()) j["types"].push_back(type_json(*t));
    j["rejected"] = nlohmann::json::array();
    for (const auto& r : registry.rejected()) j["rejected"].push_back({{"path", r.path}, {"what", r.what}, {"reason", r.reason}});
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
  }
  std::printf("%-26s %-11s %-8s %-34s %s\n", "NODE TYPE", "KIND", "VERSION", "LIBRARY", "SUMMARY");
  std::set<std::string> libs;
  for (const auto* t : registry.types()) {
    std::printf("%-26s %-11s %-8s %-34s %s\n", t->name.c_str(), t->kind.c_str(), t->version.c_str(),
                t->library_name.c_str(), t->summary.c_str());
    libs.insert(t->library_path);
  }
  std::printf("\n%zu node types from %zu libraries; search path: %s\n", registry.types().size(), libs.size(),
              core::join(registry.searched(), ":").c_str());
  if (!registry.rejected().empty()) {
    std::printf("\nRejected:\n");
    for (const auto& r : registry.rejected())
      std::printf("  %s: %s: %s\n", r.path.c_str(), r.what.c_str(), r.reason.c_str());
  }
  return 0;
}

}  // namespace roadwork::cli
