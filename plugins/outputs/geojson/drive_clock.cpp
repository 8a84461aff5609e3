#include "drive_clock.h"

#include <unistd.h>

#include <roadwork/utc.h>

namespace roadwork::outputs {
namespace {

// Nanosecond timestamps beyond this (1973-03-03) count from the epoch; no drive lasts 3 years.
constexpr Timestamp kEpochLike = 100'000'000LL * kNanosPerSecond;

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0 || !buf[0]) return "vehicle";
  return buf;
}

}  // namespace

std::string DriveClock::format(std::int64_t utc_micros) { return utc::format(utc_micros); }

Status DriveClock::open(const std::string& vehicle, const std::string& drive, const std::string& drive_start_utc) {
  vehicle_ = vehicle.empty() ? host_name() : vehicle;
  run_start_micros_ = utc::now();
  if (!drive_start_utc.empty()) {
    if (!utc::parse(drive_start_utc, &start_micros_))
      return Status::invalid("drive_start_utc '" + drive_start_utc +
                             "' is not a UTC time (e.g. 2026-05-04T08:00:00Z or 2026-05-04T10:00:00+02:00)");
    source_ = Source::kOption;
  } else {
    start_micros_ = run_start_micros_;
  }
  drive_given_ = !drive.empty();
  drive_ = drive_given_ ? drive : utc::format(source_ == Source::kOption ? start_micros_ : run_start_micros_);
  return Status::ok();
}

std::int64_t DriveClock::utc_micros(Timestamp t) {
  if (source_ == Source::kUndecided) {
    if (t >= kEpochLike) {
      source_ = Source::kSensor;
      start_micros_ = t / 1000;
      // The drive is named by its own first stamp, not by when this process started: a replay
      // of the same recording, or a map service restarted, names it the same.
      if (!drive_given_) drive_ = utc::format(start_micros_);
    } else {
      source_ = Source::kRunStart;
    }
  }
  if (source_ == Source::kSensor) return t / 1000;
  return start_micros_ + t / 1000;
}

double DriveClock::seconds_since_start(Timestamp t) {
  return static_cast<double>(utc_micros(t) - start_micros_) * 1e-6;
}

void DriveClock::describe(nlohmann::ordered_json* h) const {
  (*h)["vehicle"] = vehicle_;
  (*h)["drive"] = drive_;
  (*h)["drive_start_utc"] = utc::format(start_micros_);
  const char* src = "run_start";
  if (source_ == Source::kOption) src = "option";
  if (source_ == Source::kSensor) src = "sensor";
  (*h)["time_source"] = src;
}

}  // namespace roadwork::outputs
