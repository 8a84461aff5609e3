#include "roadwork_core/diagnostics.h"

#include <algorithm>

#include "roadwork_core/text.h"

namespace roadwork::core {

std::string SourceLoc::to_string() const {
  // Files below the current folder are shown relative to it, as the user typed them.
  std::string shown = file;
  const std::string cwd = current_dir() + "/";
  if (shown.compare(0, cwd.size(), cwd) == 0) shown = shown.substr(cwd.size());
  std::string out = shown.empty() ? "<input>" : shown;
  if (line > 0) out += ":" + std::to_string(line);
  if (line > 0 && column > 0) out += ":" + std::to_string(column);
  return out;
}

std::string Diagnostic::to_string() const {
  std::string out = loc.to_string() + ": ";
  if (!node.empty()) out += "node '" + node + "' ";
  if (!port.empty()) out += "'" + port + "' ";
  if (!node.empty() || !port.empty()) {
    out.pop_back();
    out += ": ";
  }
  return out + message;
}

void Diagnostics::add(SourceLoc loc, std::string node, std::string port, std::string message) {
  items_.push_back(Diagnostic{std::move(loc), std::move(node), std::move(port), std::move(message)});
}

void Diagnostics::append(const Diagnostics& other) {
  items_.insert(items_.end(), other.items_.begin(), other.items_.end());
}

std::string Diagnostics::to_string() const {
  std::vector<Diagnostic> sorted = items_;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Diagnostic& a, const Diagnostic& b) {
    if (a.loc.file != b.loc.file) return a.loc.file < b.loc.file;
    return a.loc.line < b.loc.line;
  });
  std::string out;
  for (const auto& d : sorted) out += d.to_string() + "\n";
  return out;
}

}  // namespace roadwork::core
