// Which vehicle and drive an output file belongs to, and the absolute UTC time of its sensor
// timestamps, so that a map service can merge the files of many vehicles and date them.
//
// Where the time comes from (`time_source` in the files):
//   "option"     the node's drive_start_utc option: UTC = start + timestamp
//   "sensor"     timestamps already count from the epoch (recorded or live ROS 2 data: any time
//                after 1973), so they are UTC
//   "run_start"  otherwise (a simulated drive counts from 0): the wall-clock time the run
//                started, taken as the drive's start
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include <roadwork/packet.h>
#include <roadwork/status.h>

namespace roadwork::outputs {

class DriveClock {
 public:
  // `vehicle` "" = this computer's host name; `drive` "" = the drive's start: the option's, the
  // first sensor stamp's (time source "sensor"), else the run's start;
  // `drive_start_utc` "" = decide from the first timestamp (see above). Invalid text: an error
  // naming the option.
  Status open(const std::string& vehicle, const std::string& drive, const std::string& drive_start_utc);

  // UTC microseconds of a sensor timestamp; the first call fixes the time source.
  std::int64_t utc_micros(Timestamp t);
  std::string utc_text(Timestamp t) { return format(utc_micros(t)); }

  // vehicle, drive, drive_start_utc (the UTC of timestamp 0 for "option"/"run_start", of the
  // first timestamp for "sensor"), time_source.
  void describe(nlohmann::ordered_json* header) const;

  // Seconds of `t` since drive_start_utc, as written in track.geojson's times_s.
  double seconds_since_start(Timestamp t);

  const std::string& vehicle() const { return vehicle_; }
  const std::string& drive() const { return drive_; }

  static std::string format(std::int64_t utc_micros);

 private:
  enum class Source { kUndecided, kOption, kSensor, kRunStart };
  std::string vehicle_;
  std::string drive_;
  bool drive_given_ = false;
  Source source_ = Source::kUndecided;
  std::int64_t start_micros_ = 0;  // UTC of the drive's start
  std::int64_t run_start_micros_ = 0;
};

}  // namespace roadwork::outputs
