// Scenario diagnostics: every problem found while reading and building a scenario, each with the
// file and 1-based line it comes from, so `roadwork-sim validate` can report them all at once.
#pragma once

#include <string>
#include <vector>

namespace roadwork::sim {

struct Diagnostic {
  std::string file;
  int line = 0;    // 1-based; 0 when not tied to a line
  int column = 0;  // 1-based; 0 when unknown
  std::string message;

  // "file:line:column: error: message"
  std::string to_string() const;
};

class Diagnostics {
 public:
  explicit Diagnostics(std::string file = {}) : file_(std::move(file)) {}

  void error(int line, std::string message, int column = 0);
  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  const std::vector<Diagnostic>& items() const { return items_; }
  const std::string& file() const { return file_; }
  // One diagnostic per line, in the order found.
  std::string to_string() const;

 private:
  std::string file_;
  std::vector<Diagnostic> items_;
};

// Edit distance (insert/delete/substitute, unit costs).
int edit_distance(const std::string& a, const std::string& b);

// " (did you mean 'x'?)" for the closest candidate within a small edit distance, else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace roadwork::sim
