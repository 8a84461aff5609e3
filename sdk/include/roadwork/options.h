// Option schema (declared in a node's contract) and option values (handed to open()).
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace roadwork {

enum class OptionType {
  kBool,
  kInt,
  kDouble,
  kString,
  kPath,     // a file or folder; relative paths resolve against the file that set them
  kDoubles,  // a list of numbers, e.g. camera intrinsics
  kStrings,  // a list of strings, e.g. class names
};

inline const char* option_type_name(OptionType t) {
  switch (t) {
    case OptionType::kBool: return "bool";
    case OptionType::kInt: return "int";
    case OptionType::kDouble: return "double";
    case OptionType::kString: return "string";
    case OptionType::kPath: return "path";
    case OptionType::kDoubles: return "list of numbers";
    case OptionType::kStrings: return "list of strings";
  }
  return "?";
}

// One value. Stored as the parsed form of its type; lists keep their elements.
struct OptionValue {
  OptionType type = OptionType::kString;
  bool b = false;
  std::int64_t i = 0;
  double d = 0.0;
  std::string s;               // string and path (resolved, absolute once validated)
  std::vector<double> numbers; // kDoubles
  std::vector<std::string> strings;  // kStrings

  static OptionValue of_bool(bool v) { OptionValue o; o.type = OptionType::kBool; o.b = v; return o; }
  static OptionValue of_int(std::int64_t v) { OptionValue o; o.type = OptionType::kInt; o.i = v; return o; }
  static OptionValue of_double(double v) { OptionValue o; o.type = OptionType::kDouble; o.d = v; return o; }
  static OptionValue of_string(std::string v) { OptionValue o; o.type = OptionType::kString; o.s = std::move(v); return o; }
  static OptionValue of_path(std::string v) { OptionValue o; o.type = OptionType::kPath; o.s = std::move(v); return o; }
  static OptionValue of_doubles(std::vector<double> v) { OptionValue o; o.type = OptionType::kDoubles; o.numbers = std::move(v); return o; }
  static OptionValue of_strings(std::vector<std::string> v) { OptionValue o; o.type = OptionType::kStrings; o.strings = std::move(v); return o; }

  // Human form used by `roadwork plugins TYPE` and error messages.
  std::string to_string() const {
    switch (type) {
      case OptionType::kBool: return b ? "true" : "false";
      case OptionType::kInt: return std::to_string(i);
      case OptionType::kDouble: return number_text(d);
      case OptionType::kString:
      case OptionType::kPath: return s.empty() ? "\"\"" : s;
      case OptionType::kDoubles: {
        std::string out = "[";
        for (size_t k = 0; k < numbers.size(); ++k) out += (k ? ", " : "") + number_text(numbers[k]);
        return out + "]";
      }
      case OptionType::kStrings: {
        std::string out = "[";
        for (size_t k = 0; k < strings.size(); ++k) out += (k ? ", " : "") + strings[k];
        return out + "]";
      }
    }
    return "";
  }

  // Shortest form that reads back as the same number ("0.5", "50", "1e-06").
  static std::string number_text(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", x);
    return buf;
  }
};

// Schema of one option.
struct OptionSpec {
  std::string name;
  OptionType type = OptionType::kString;
  OptionValue default_value;
  bool required = false;           // no default: the graph must set it
  std::optional<double> min;       // numeric range, inclusive (applies to each list element)
  std::optional<double> max;
  std::vector<std::string> choices;  // allowed string values, empty = any
  bool must_exist = false;         // paths: validation fails if the file is missing
  bool allow_empty_path = true;    // paths: "" means "not set"
  std::string doc;                 // one line

  OptionSpec& range(double lo, double hi) { min = lo; max = hi; return *this; }
  OptionSpec& at_least(double lo) { min = lo; return *this; }
  OptionSpec& at_most(double hi) { max = hi; return *this; }
  OptionSpec& one_of(std::vector<std::string> c) { choices = std::move(c); return *this; }
  OptionSpec& existing() { must_exist = true; return *this; }
  OptionSpec& mandatory() { required = true; return *this; }
  OptionSpec& describe(std::string d) { doc = std::move(d); return *this; }
};

// The validated option values of one node instance: every declared option is present (defaults
// filled in), typed as declared, within range. Accessors never fail for declared names; an
// undeclared name returns the type's zero value (a programming error caught by the node's tests).
class Options {
 public:
  Options() = default;
  explicit Options(std::map<std::string, OptionValue> values) : values_(std::move(values)) {}

  bool has(const std::string& name) const { return values_.count(name) != 0; }
  const OptionValue* find(const std::string& name) const {
    auto it = values_.find(name);
    return it == values_.end() ? nullptr : &it->second;
  }
  bool get_bool(const std::string& name) const { auto* v = find(name); return v ? v->b : false; }
  std::int64_t get_int(const std::string& name) const { auto* v = find(name); return v ? v->i : 0; }
  double get_double(const std::string& name) const {
    auto* v = find(name);
    if (!v) return 0.0;
    return v->type == OptionType::kInt ? static_cast<double>(v->i) : v->d;
  }
  std::string get_string(const std::string& name) const { auto* v = find(name); return v ? v->s : std::string(); }
  // Absolute path, or "" when not set.
  std::string get_path(const std::string& name) const { return get_string(name); }
  std::vector<double> get_doubles(const std::string& name) const { auto* v = find(name); return v ? v->numbers : std::vector<double>{}; }
  std::vector<std::string> get_strings(const std::string& name) const { auto* v = find(name); return v ? v->strings : std::vector<std::string>{}; }

  const std::map<std::string, OptionValue>& values() const { return values_; }
  void set(const std::string& name, OptionValue v) { values_[name] = std::move(v); }

 private:
  std::map<std::string, OptionValue> values_;
};

}  // namespace roadwork
