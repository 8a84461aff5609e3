#include "roadwork_core/option_values.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <roadwork/parse.h>

#include "roadwork_core/search_path.h"
#include "roadwork_core/text.h"

namespace roadwork::core {
namespace {

bool parse_bool(const RawValue& v, bool* out) {
  if (v.kind != RawValue::Kind::kScalar) return false;
  std::string s = v.scalar;
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  if (s == "true" || s == "yes" || s == "on") { *out = true; return true; }
  if (s == "false" || s == "no" || s == "off") { *out = false; return true; }
  return false;
}

bool parse_int(const RawValue& v, std::int64_t* out) {
  long long x = 0;
  if (v.kind != RawValue::Kind::kScalar || !parse_integer(v.scalar, &x)) return false;
  *out = x;
  return true;
}

bool parse_double(const RawValue& v, double* out) {
  return v.kind == RawValue::Kind::kScalar && parse_number(v.scalar, out);
}

std::string range_text(const OptionSpec& s) {
  if (s.min && s.max) return "from " + OptionValue::number_text(*s.min) + " to " + OptionValue::number_text(*s.max);
  if (s.min) return "at least " + OptionValue::number_text(*s.min);
  if (s.max) return "at most " + OptionValue::number_text(*s.max);
  return "";
}

bool in_range(const OptionSpec& s, double x) { return (!s.min || x >= *s.min) && (!s.max || x <= *s.max); }

}  // namespace

bool parse_option_value(const OptionSpec& spec, const RawValue& raw, OptionValue* out, std::string* error) {
  const std::string shown = raw.to_string();
  OptionValue v;
  v.type = spec.type;
  switch (spec.type) {
    case OptionType::kBool:
      if (!parse_bool(raw, &v.b)) { *error = "expected true or false, got '" + shown + "'"; return false; }
      break;
    case OptionType::kInt:
      if (!parse_int(raw, &v.i)) { *error = "expected an integer, got '" + shown + "'"; return false; }
      if (!in_range(spec, static_cast<double>(v.i))) { *error = "value " + shown + " out of range: expected " + range_text(spec); return false; }
      break;
    case OptionType::kDouble:
      if (!parse_double(raw, &v.d)) { *error = "expected a number, got '" + shown + "'"; return false; }
      if (!in_range(spec, v.d)) { *error = "value " + shown + " out of range: expected " + range_text(spec); return false; }
      break;
    case OptionType::kString:
      if (raw.kind != RawValue::Kind::kScalar) { *error = "expected a text value, got '" + shown + "'"; return false; }
      v.s = raw.scalar;
      if (!spec.choices.empty() && std::find(spec.choices.begin(), spec.choices.end(), v.s) == spec.choices.end()) {
        *error = "'" + v.s + "' is not one of: " + join(spec.choices, ", ") + did_you_mean(v.s, spec.choices);
        return false;
      }
      break;
    case OptionType::kPath:
      if (raw.kind != RawValue::Kind::kScalar) { *error = "expected a file path, got '" + shown + "'"; return false; }
    {
      // A file the node reads may also come from the graph search path (search_path.h).
      std::vector<std::string> looked;
      v.s = raw.scalar.empty()   ? std::string()
            : spec.must_exist    ? resolve_graph_path(raw.scalar, raw.base_dir, &looked)
                                 : absolute_path(raw.scalar, raw.base_dir);
      if (v.s.empty() && (!spec.allow_empty_path || spec.required)) { *error = "a file path is required"; return false; }
      if (!v.s.empty() && spec.must_exist && !file_exists(v.s)) {
        *error = "file '" + raw.scalar + "' not found (looked for " + join(looked, ", ") + ")";
        return false;
      }
    }
      break;
    case OptionType::kDoubles: {
      std::vector<RawValue> items = raw.kind == RawValue::Kind::kSequence ? raw.items : std::vector<RawValue>{raw};
      for (const auto& item : items) {
        double x;
        if (!parse_double(item, &x)) { *error = "expected a list of numbers, got '" + shown + "'"; return false; }
        if (!in_range(spec, x)) { *error = "element " + item.to_string() + " out of range: expected " + range_text(spec); return false; }
        v.numbers.push_back(x);
      }
      break;
    }
    case OptionType::kStrings: {
      std::vector<RawValue> items = raw.kind == RawValue::Kind::kSequence ? raw.items : std::vector<RawValue>{raw};
      for (const auto& item : items) {
        if (item.kind != RawValue::Kind::kScalar) { *error = "expected a list of text values, got '" + shown + "'"; return false; }
        if (!spec.choices.empty() && std::find(spec.choices.begin(), spec.choices.end(), item.scalar) == spec.choices.end()) {
          *error = "'" + item.scalar + "' is not one of: " + join(spec.choices, ", ");
          return false;
        }
        v.strings.push_back(item.scalar);
      }
      break;
    }
  }
  *out = std::move(v);
  return true;
}

Options resolve_options(const Contract& contract, const std::vector<std::pair<std::string, RawValue>>& given,
                        const std::string& node, const SourceLoc& node_loc, Diagnostics& diags) {
  Options opts;
  std::vector<std::string> names;
  for (const auto& spec : contract.options()) names.push_back(spec.name);
  // An option that is given but has a bad value is reported once, as bad, not also as missing.
  std::set<std::string> given_names;
  for (const auto& [name, raw] : given) {
    given_names.insert(name);
    const OptionSpec* spec = contract.find_option(name);
    if (!spec) {
      diags.add(raw.loc.line ? raw.loc : node_loc, node, name,
                "unknown option '" + name + "'" + did_you_mean(name, names) +
                    (names.empty() ? std::string(" (this node type has no options)") : ""));
      continue;
    }
    OptionValue v;
    std::string err;
    if (!parse_option_value(*spec, raw, &v, &err)) {
      diags.add(raw.loc.line ? raw.loc : node_loc, node, name, "option '" + name + "' (" + option_type_name(spec->type) + "): " + err);
      continue;
    }
    opts.set(name, std::move(v));
  }
  for (const auto& spec : contract.options()) {
    if (opts.has(spec.name) || given_names.count(spec.name)) continue;
    if (spec.required) {
      diags.add(node_loc, node, spec.name, "missing required option '" + spec.name + "' (" + option_type_name(spec.type) + "): " + spec.doc);
      continue;
    }
    opts.set(spec.name, spec.default_value);
  }
  return opts;
}

}  // namespace roadwork::core
