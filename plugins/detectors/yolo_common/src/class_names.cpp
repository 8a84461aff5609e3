#include "roadwork_yolo/class_names.h"

#include <algorithm>
#include <cctype>
#include <map>

#include <roadwork/messages.h>
#include <roadwork/parse.h>

namespace roadwork::yolo {

namespace {

void skip_space(const std::string& s, std::size_t* i) {
  while (*i < s.size() && std::isspace(static_cast<unsigned char>(s[*i]))) ++*i;
}

bool read_quoted(const std::string& s, std::size_t* i, std::string* out) {
  if (*i >= s.size() || (s[*i] != '\'' && s[*i] != '"')) return false;
  const char q = s[(*i)++];
  out->clear();
  while (*i < s.size() && s[*i] != q) {
    if (s[*i] == '\\' && *i + 1 < s.size()) ++*i;
    out->push_back(s[(*i)++]);
  }
  if (*i >= s.size()) return false;
  ++*i;
  return true;
}

// Digits only, and few enough for an int: a class index.
bool class_index(const std::string& digits, int* v) {
  long long x = 0;
  if (digits.empty() || !std::all_of(digits.begin(), digits.end(), ::isdigit) || !parse_integer(digits, &x) || x > 1'000'000)
    return false;
  *v = static_cast<int>(x);
  return true;
}

bool read_int(const std::string& s, std::size_t* i, int* v) {
  std::size_t start = *i;
  // JSON object keys are quoted: "0": "barrier"
  std::string quoted;
  if (read_quoted(s, i, &quoted)) {
    if (!class_index(quoted, v)) { *i = start; return false; }
    return true;
  }
  while (*i < s.size() && std::isdigit(static_cast<unsigned char>(s[*i]))) ++*i;
  if (*i == start || !class_index(s.substr(start, *i - start), v)) { *i = start; return false; }
  return true;
}

}  // namespace

Status parse_names(const std::string& text, std::vector<std::string>* names) {
  names->clear();
  std::size_t i = 0;
  skip_space(text, &i);
  if (i >= text.size()) return Status::invalid("empty class names");
  const char open = text[i];
  if (open != '{' && open != '[') return Status::invalid("class names must be a dict {0: 'name', ...} or a list: " + text);
  const char close = open == '{' ? '}' : ']';
  ++i;
  std::map<int, std::string> by_index;
  int next = 0;
  for (;;) {
    skip_space(text, &i);
    if (i < text.size() && text[i] == close) break;
    int index = next;
    if (open == '{') {
      if (!read_int(text, &i, &index)) return Status::invalid("bad class index in names: " + text);
      skip_space(text, &i);
      if (i >= text.size() || text[i] != ':') return Status::invalid("expected ':' in names: " + text);
      ++i;
      skip_space(text, &i);
    }
    std::string name;
    if (!read_quoted(text, &i, &name)) return Status::invalid("expected a quoted class name in names: " + text);
    if (by_index.count(index)) return Status::invalid("class index " + std::to_string(index) + " repeated in names");
    by_index[index] = name;
    next = index + 1;
    skip_space(text, &i);
    if (i < text.size() && text[i] == ',') { ++i; continue; }
    if (i < text.size() && text[i] == close) break;
    return Status::invalid("expected ',' or '" + std::string(1, close) + "' in names: " + text);
  }
  for (const auto& [k, v] : by_index) {
    if (k != static_cast<int>(names->size())) return Status::invalid("class indices in names are not 0..n-1: " + text);
    names->push_back(v);
  }
  if (names->empty()) return Status::invalid("empty class names");
  return Status::ok();
}

int object_class_for_name(const std::string& raw) {
  std::string n;
  for (char ch : raw) {
    if (ch == ' ' || ch == '-') n.push_back('_');
    else n.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
  }
  if (const int c = class_from_name(n); c >= 0) return c;
  static const std::map<std::string, int> aliases = {
      {"cone", kTrafficCone},
      {"trafficcone", kTrafficCone},
      {"barricade", kBarrier},
      {"barrier_board", kBarrier},
      {"pass_left", kPanelPassLeft},
      {"vertical_panel_pass_left", kPanelPassLeft},
      {"vertical_panel_left", kPanelPassLeft},
      {"panel_left", kPanelPassLeft},
      {"pass_right", kPanelPassRight},
      {"vertical_panel_pass_right", kPanelPassRight},
      {"vertical_panel_right", kPanelPassRight},
      {"panel_right", kPanelPassRight},
  };
  auto it = aliases.find(n);
  return it == aliases.end() ? -1 : it->second;
}

}  // namespace roadwork::yolo
