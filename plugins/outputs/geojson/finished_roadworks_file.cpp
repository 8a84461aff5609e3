#include "finished_roadworks_file.h"

#include <utility>

#include <roadwork/output_file.h>

namespace roadwork::outputs {

FinishedRoadworksFile::FinishedRoadworksFile(std::string path, GeoJsonOptions options, DriveClock clock)
    : path_(std::move(path)), options_(options), clock_(std::move(clock)) {}

Status FinishedRoadworksFile::open() { return write(); }

Status FinishedRoadworksFile::add(const Roadwork& rw) {
  std::vector<Json> features;
  ROADWORK_RETURN_IF_ERROR(roadwork_features(rw, options_, &features));
  if (!origin_ && rw.has_origin) origin_ = rw.origin;
  Entry entry;
  entry.id = rw.id;
  for (auto& f : features) {
    if (!clock_.vehicle().empty()) {
      f["properties"]["first_seen_utc"] = clock_.utc_text(rw.first_seen);
      f["properties"]["last_seen_utc"] = clock_.utc_text(rw.last_seen);
    }
    entry.features.push_back(f.dump());
  }
  bool replaced = false;
  for (auto& e : entries_)
    if (e.id == rw.id) { e = std::move(entry); replaced = true; break; }
  if (!replaced) entries_.push_back(std::move(entry));
  return write();
}

std::string FinishedRoadworksFile::text() const {
  // One feature per line: valid JSON that still diffs and greps well.
  std::string out = "{\"type\":\"FeatureCollection\",\"roadwork\":";
  Json header = detected_header(origin_ ? &*origin_ : nullptr);
  if (!clock_.vehicle().empty()) clock_.describe(&header);
  out += header.dump();
  out += ",\"features\":[";
  bool first = true;
  for (const auto& e : entries_)
    for (const auto& f : e.features) {
      out += first ? "\n" : ",\n";
      out += f;
      first = false;
    }
  out += "\n]}\n";
  return out;
}

Status FinishedRoadworksFile::write() const { return write_file_atomically(path_, text()); }

}  // namespace roadwork::outputs
