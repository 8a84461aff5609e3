// The `roadworks.geojson` file of a run, rewritten durably each time a roadwork finishes.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drive_clock.h"
#include "roadwork_geojson.h"

namespace roadwork::outputs {

class FinishedRoadworksFile {
 public:
  // With an opened `clock`, the header names the vehicle and drive and every feature carries
  // first_seen_utc / last_seen_utc; without one (a default DriveClock), neither.
  FinishedRoadworksFile(std::string path, GeoJsonOptions options, DriveClock clock = {});

  // Writes an empty FeatureCollection, so the file exists even for a drive without roadworks.
  Status open();
  // Adds (or replaces, for an id already written) one finished roadwork and rewrites the file.
  Status add(const Roadwork& rw);

  const std::string& path() const { return path_; }
  size_t roadwork_count() const { return entries_.size(); }
  // The file's current text.
  std::string text() const;

 private:
  struct Entry {
    std::uint64_t id = 0;
    std::vector<std::string> features;  // serialized: finished sites are kept as text only
  };
  Status write() const;

  std::string path_;
  GeoJsonOptions options_;
  DriveClock clock_;
  std::optional<GeoOrigin> origin_;
  std::vector<Entry> entries_;
};

}  // namespace roadwork::outputs
