// Problems found in graph files, option values and plugin libraries, each with its place.
#pragma once

#include <string>
#include <vector>

namespace roadwork::core {

// A place in a source file; line and column are 1-based, 0 = unknown.
struct SourceLoc {
  std::string file;
  int line = 0;
  int column = 0;

  std::string to_string() const;  // "graphs/x.yaml:12:5" (or just the file)
};

struct Diagnostic {
  SourceLoc loc;
  std::string node;     // node name, if the problem belongs to one
  std::string port;     // port or option, if any
  std::string message;  // what is wrong and what was expected

  // "graphs/x.yaml:12:5: node 'matcher' port 'DETECTIONS': message"
  std::string to_string() const;
};

class Diagnostics {
 public:
  void add(SourceLoc loc, std::string node, std::string port, std::string message);
  void add(Diagnostic d) { items_.push_back(std::move(d)); }
  void append(const Diagnostics& other);
  bool empty() const { return items_.empty(); }
  size_t size() const { return items_.size(); }
  const std::vector<Diagnostic>& items() const { return items_; }
  // One per line, in file order.
  std::string to_string() const;

 private:
  std::vector<Diagnostic> items_;
};

}  // namespace roadwork::core
