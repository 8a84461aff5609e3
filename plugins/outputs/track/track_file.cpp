#include "track_file.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>
#include <roadwork/geo.h>
#include <roadwork/output_file.h>

namespace roadwork::outputs {

TrackFile::TrackFile(std::string path, TrackOptions options, DriveClock clock)
    : path_(std::move(path)), options_(options), clock_(std::move(clock)) {}

Status TrackFile::open() { return write(); }

Status TrackFile::add(Timestamp t, const Vec2& position, const GeoOrigin& origin) {
  if (!std::isfinite(position.x()) || !std::isfinite(position.y()))
    return Status::invalid("odometry position is not finite", "ODOM");
  if (origin_ && (origin_->latitude != origin.latitude || origin_->longitude != origin.longitude))
    return Status::invalid("the geo origin changed during the drive; a track needs one local frame", "ORIGIN");
  if (!frame_) frame_.emplace(origin);  // one local frame per drive (checked above)
  origin_ = origin;
  if (!times_s_.empty() && clock_.seconds_since_start(t) < times_s_.back())
    return Status::invalid("odometry time went backwards", "ODOM");
  const bool first = local_.empty();
  if (first || (position - local_.back()).norm() >= options_.min_spacing_m) {
    if (!first) length_m_ += (position - local_.back()).norm();
    const auto ll = frame_->to_lonlat(position);
    local_.push_back(position);
    lonlat_.emplace_back(std::round(ll.lon * 1e9) / 1e9, std::round(ll.lat * 1e9) / 1e9);
    times_s_.push_back(std::round(clock_.seconds_since_start(t) * 1e3) / 1e3);
    have_pending_ = false;
  } else {
    have_pending_ = true;
    pending_t_ = t;
    pending_ = position;
  }
  // Each rewrite costs the whole track; spacing them by the track's length as well (1 s per
  // 1000 points) keeps a 2-hour drive's I/O linear instead of quadratic.
  const double every_s = std::max(options_.rewrite_every_s, 1e-3 * static_cast<double>(lonlat_.size()));
  if (first || t - last_write_ >= from_seconds(every_s)) {
    last_write_ = t;
    return write();
  }
  return Status::ok();
}

Status TrackFile::close() {
  if (have_pending_ && origin_) {
    // Keep where the drive ended, even if it was closer than the spacing.
    options_.min_spacing_m = 0.0;
    const GeoOrigin o = *origin_;
    ROADWORK_RETURN_IF_ERROR(add(pending_t_, pending_, o));
  }
  return write();
}

std::string TrackFile::text() const {
  using Json = nlohmann::ordered_json;
  Json header;
  header["kind"] = "track";
  header["format_version"] = 1;
  clock_.describe(&header);
  Json coords = Json::array();
  for (const auto& [lon, lat] : lonlat_) coords.push_back({lon, lat});
  Json props;
  props["vehicle"] = clock_.vehicle();
  props["drive"] = clock_.drive();
  props["length_m"] = std::round(length_m_ * 100) / 100;
  props["times_s"] = times_s_;
  Json features = Json::array();
  if (lonlat_.size() >= 2) {
    Json f;
    f["type"] = "Feature";
    f["id"] = "track";
    f["geometry"] = {{"type", "LineString"}, {"coordinates", coords}};
    f["properties"] = props;
    features.push_back(f);
  }
  Json doc;
  doc["type"] = "FeatureCollection";
  doc["roadwork"] = header;
  doc["features"] = features;
  return doc.dump() + "\n";
}

Status TrackFile::write() { return write_file_atomically(path_, text()); }

}  // namespace roadwork::outputs
