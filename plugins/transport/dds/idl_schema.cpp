#include "idl_schema.h"

#include <map>
#include <regex>
#include <set>
#include <vector>

namespace roadwork::dds {

const std::map<std::string, std::string>& idl_texts();  // generated: idl_texts.cpp

std::string idl_schema(const std::string& ros_type) {
  const auto& texts = idl_texts();
  if (!texts.count(ros_type)) return {};
  static const std::regex include("#include \"([A-Za-z0-9_/]+)\\.idl\"");
  std::string out;
  std::set<std::string> done;
  std::vector<std::string> todo = {ros_type};
  while (!todo.empty()) {
    const std::string t = todo.front();
    todo.erase(todo.begin());
    if (!done.insert(t).second) continue;
    auto it = texts.find(t);
    if (it == texts.end()) continue;
    if (!out.empty()) out += std::string(80, '=') + "\nIDL: " + t + "\n";
    out += it->second;
    for (std::sregex_iterator m(it->second.begin(), it->second.end(), include), end; m != end; ++m)
      todo.push_back((*m)[1].str());
  }
  return out;
}

}  // namespace roadwork::dds
