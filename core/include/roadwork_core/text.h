// Small string helpers used across the runtime.
#pragma once

#include <string>
#include <vector>

namespace roadwork::core {

// Levenshtein distance.
size_t edit_distance(const std::string& a, const std::string& b);
// " (did you mean 'x'?)" for the closest candidate within a small distance, else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);
std::vector<std::string> split(const std::string& s, char sep);
std::string join(const std::vector<std::string>& parts, const std::string& sep);
bool starts_with(const std::string& s, const std::string& prefix);
bool ends_with(const std::string& s, const std::string& suffix);

// Paths
std::string absolute_path(const std::string& path, const std::string& base_dir);
std::string parent_dir(const std::string& path);
std::string current_dir();
bool file_exists(const std::string& path);

}  // namespace roadwork::core
