#include "roadwork_sim/diagnostics.h"

#include <algorithm>

namespace roadwork::sim {

std::string Diagnostic::to_string() const {
  std::string out = file.empty() ? std::string("<scenario>") : file;
  if (line > 0) out += ":" + std::to_string(line);
  if (line > 0 && column > 0) out += ":" + std::to_string(column);
  return out + ": error: " + message;
}

void Diagnostics::error(int line, std::string message, int column) {
  items_.push_back(Diagnostic{file_, line, column, std::move(message)});
}

std::string Diagnostics::to_string() const {
  std::string out;
  for (const auto& d : items_) out += d.to_string() + "\n";
  return out;
}

int edit_distance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  int best = 1 << 30;
  std::string best_word;
  for (const auto& c : candidates) {
    const int d = edit_distance(word, c);
    if (d < best) { best = d; best_word = c; }
  }
  // Allow roughly one typo per three characters, at least one, at most three.
  const int limit = std::clamp(static_cast<int>(word.size()) / 3, 1, 3);
  if (best_word.empty() || best > limit) return {};
  return " (did you mean '" + best_word + "'?)";
}

}  // namespace roadwork::sim
