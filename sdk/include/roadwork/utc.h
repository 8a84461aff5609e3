// Absolute UTC times as microseconds since 1970-01-01T00:00:00Z, and their RFC 3339 text.
//
// Sensor timestamps (packet.h) are nanoseconds of some clock: since the epoch for recorded and
// live ROS 2 data, since the start of the drive for simulated drives. Outputs that others read
// later (maps, feeds) need absolute dates; these helpers convert without the process's time zone.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace roadwork::utc {

constexpr std::int64_t kMicrosPerSecond = 1'000'000;

namespace detail {

// Days since 1970-01-01 of a proleptic Gregorian date (Howard Hinnant's algorithm), so UTC
// conversion never depends on the process's time zone the way mktime does.
inline std::int64_t days_from_civil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

inline void civil_from_days(std::int64_t z, std::int64_t* y, unsigned* m, unsigned* d) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  *d = doy - (153 * mp + 2) / 5 + 1;
  *m = mp < 10 ? mp + 3 : mp - 9;
  *y = static_cast<std::int64_t>(yoe) + era * 400 + (*m <= 2);
}

inline unsigned days_in_month(std::int64_t y, unsigned m) {
  static const unsigned kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  return m == 2 && leap ? 29 : kDays[m - 1];
}

inline bool digits(const std::string& s, size_t pos, size_t n, int* out) {
  if (pos + n > s.size()) return false;
  int v = 0;
  for (size_t i = pos; i < pos + n; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    v = v * 10 + (s[i] - '0');
  }
  *out = v;
  return true;
}

}  // namespace detail

// "2026-12-22T14:06:24Z", with ".123456" when the time has a fraction of a second.
inline std::string format(std::int64_t t) {
  std::int64_t secs = t / kMicrosPerSecond;
  std::int64_t micros = t % kMicrosPerSecond;
  if (micros < 0) {
    micros += kMicrosPerSecond;
    secs -= 1;
  }
  std::int64_t days = secs / 86400;
  std::int64_t rem = secs % 86400;
  if (rem < 0) {
    rem += 86400;
    days -= 1;
  }
  std::int64_t y;
  unsigned m, d;
  detail::civil_from_days(days, &y, &m, &d);
  char buf[48];
  const int hh = static_cast<int>(rem / 3600), mm = static_cast<int>(rem / 60 % 60), ss = static_cast<int>(rem % 60);
  if (micros == 0)
    std::snprintf(buf, sizeof buf, "%04lld-%02u-%02uT%02d:%02d:%02dZ", static_cast<long long>(y), m, d, hh, mm, ss);
  else
    std::snprintf(buf, sizeof buf, "%04lld-%02u-%02uT%02d:%02d:%02d.%06lldZ", static_cast<long long>(y), m, d, hh, mm,
                  ss, static_cast<long long>(micros));
  return buf;
}

// RFC 3339 with a Z or +hh:mm offset ("2026-12-22T14:06:24.5Z", "...+01:00"), or a bare date
// ("2026-12-22", midnight UTC). False for anything else, a time of day without offset included.
inline bool parse(const std::string& s, std::int64_t* out) {
  int y, mo, d;
  if (!detail::digits(s, 0, 4, &y) || s.size() < 10 || s[4] != '-' || !detail::digits(s, 5, 2, &mo) || s[7] != '-' ||
      !detail::digits(s, 8, 2, &d))
    return false;
  if (mo < 1 || mo > 12 || d < 1 || d > static_cast<int>(detail::days_in_month(y, static_cast<unsigned>(mo)))) return false;
  std::int64_t secs = detail::days_from_civil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d)) * 86400;
  if (s.size() == 10) {
    *out = secs * kMicrosPerSecond;
    return true;
  }
  int hh, mi, ss;
  if ((s[10] != 'T' && s[10] != 't' && s[10] != ' ') || !detail::digits(s, 11, 2, &hh) || s.size() < 19 || s[13] != ':' ||
      !detail::digits(s, 14, 2, &mi) || s[16] != ':' || !detail::digits(s, 17, 2, &ss))
    return false;
  if (hh > 23 || mi > 59 || ss > 60) return false;  // 60: a leap second, counted as the next one
  secs += hh * 3600 + mi * 60 + ss;
  size_t pos = 19;
  std::int64_t micros = 0;
  if (pos < s.size() && s[pos] == '.') {
    ++pos;
    int n = 0;
    while (pos < s.size() && s[pos] >= '0' && s[pos] <= '9') {
      if (n < 6) micros = micros * 10 + (s[pos] - '0');
      ++n;
      ++pos;
    }
    if (n == 0) return false;
    for (int i = n; i < 6; ++i) micros *= 10;
  }
  if (pos == s.size()) return false;  // a time of day needs its offset: local times are ambiguous
  if (s[pos] == 'Z' || s[pos] == 'z') {
    ++pos;
  } else if (s[pos] == '+' || s[pos] == '-') {
    const int sign = s[pos] == '+' ? 1 : -1;
    int oh, om;
    if (!detail::digits(s, pos + 1, 2, &oh) || pos + 3 >= s.size() || s[pos + 3] != ':' || !detail::digits(s, pos + 4, 2, &om))
      return false;
    if (oh > 23 || om > 59) return false;
    secs -= sign * (oh * 3600 + om * 60);
    pos += 6;
  } else {
    return false;
  }
  if (pos != s.size()) return false;
  *out = secs * kMicrosPerSecond + micros;
  return true;
}

inline std::int64_t now() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace roadwork::utc
