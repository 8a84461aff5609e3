// Strict text-to-number parsing for options, command lines and text formats: the whole text must
// be the number. std::stod accepts "3abc" and throws on "abc"; strtod alone accepts "" as 0 and
// "nan" as a number that slips through every range check (nan < 0 and nan > 250 are both false).
#pragma once

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

namespace roadwork {

// A finite number written in full ("12", "-0.5", "1e3"; not "", " 1", "1x", "nan", "inf", "1e999").
inline bool parse_number(const std::string& text, double* out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return false;
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(x)) return false;
  *out = x;
  return true;
}

// A base-10 integer written in full, within long long.
inline bool parse_integer(const std::string& text, long long* out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return false;
  errno = 0;
  char* end = nullptr;
  const long long x = std::strtoll(text.c_str(), &end, 10);
  if (errno != 0 || end != text.c_str() + text.size()) return false;
  *out = x;
  return true;
}

}  // namespace roadwork
