// A past drive's outputs as a DriveReport: `roadworks.geojson` (output.geojson) and, beside it,
// `track.geojson` (output.track).
#pragma once

#include <optional>
#include <string>

#include "roadwork_map/model.h"

namespace roadwork::map {

struct DriveFileOptions {
  std::string vehicle;     // overrides the file's; needed when the file names none
  std::string drive;       // overrides the file's
  // For files written with times since the start only; a file whose header gives its start,
  // or whose features carry UTC times, keeps its own.
  std::optional<UtcMicros> drive_start;
};

// `path` is a run's output folder or a roadworks.geojson file; track.geojson is read from the
// same folder when it is there. MapError naming the file and feature for anything malformed,
// for a file in local metres (no lon/lat), or without absolute times and no drive_start.
DriveReport load_drive(const std::string& path, const DriveFileOptions& options = {});

// The same from the files' text (`path`, `track_path` name them in messages): what load_drive
// reads, and what the fuzz target feeds.
DriveReport parse_drive(const std::string& roadworks_text, const std::string& path,
                        const std::optional<std::string>& track_text, const std::string& track_path,
                        const DriveFileOptions& options = {});

}  // namespace roadwork::map
