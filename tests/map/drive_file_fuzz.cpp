// Fuzz target for the map's reader of vehicles' files (map/src/drive_files.cpp): the text of a
// roadworks.geojson, or of a track.geojson beside a valid one, as any upload to the map service
// may bring. Either a MapError or a drive whose every report names its vehicle and drive and
// whose track has a time per point; never a crash, a hang or another exception.
//
// The first byte picks the case (bit 2: the rest is the track) and the options (bit 0: a
// --vehicle, bit 1: a --drive-start). With -DMAP_FUZZ_STANDALONE_MAIN it builds without
// libFuzzer and runs every file of the folders it is given once (the seed corpus smoke test).
#include <cstdint>
#include <cstdio>
#include <string>

#include <roadwork_map/drive_files.h>

namespace {

using namespace roadwork::map;

[[noreturn]] void invariant_broken(const char* what) {
  std::fprintf(stderr, "drive_file_fuzz: invariant broken: %s\n", what);
  __builtin_trap();
}

// A roadworks.geojson with one site: the partner of a fuzzed track.
const char* const kRoadworks =
    R"({"type":"FeatureCollection","roadwork":{"kind":"detected","format_version":1,"vehicle":"car-a",)"
    R"("drive":"d1","drive_start_utc":"2026-05-01T08:00:00Z","time_source":"option"},"features":[)"
    R"({"type":"Feature","geometry":{"type":"Polygon","coordinates":[[[13.41,52.52],[13.4105,52.52],)"
    R"([13.4105,52.5201],[13.41,52.52]]]},"properties":{"roadwork_id":1,"polygon":"hull","frame":"wgs84",)"
    R"("first_seen_s":2.4,"last_seen_s":11.8,"start":{"lon":13.41,"lat":52.52},"end":{"lon":13.4105,"lat":52.52},)"
    R"("far_corner":{"lon":13.4105,"lat":52.5201},"length_m":34.0,"depth_m":11.0,)"
    R"("objects":{"barrier":0,"traffic_cone":0,"panel_pass_left":4,"panel_pass_right":0}}}]})";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  DriveFileOptions o;
  if (data[0] & 1) o.vehicle = "fuzz-car";
  if (data[0] & 2) o.drive_start = 1'780'000'000'000'000LL;
  const bool track = (data[0] & 4) != 0;
  try {
    const DriveReport d = track ? parse_drive(kRoadworks, "roadworks.geojson", text, "track.geojson", o)
                                : parse_drive(text, "roadworks.geojson", std::nullopt, "", o);
    if (d.vehicle.empty() || d.drive.empty()) invariant_broken("a drive without vehicle or drive name");
    for (const auto& r : d.reports)
      if (r.vehicle != d.vehicle || r.drive != d.drive) invariant_broken("a report of another drive");
    if (d.track && (d.track->points.size() != d.track->times.size() || d.track->points.size() < 2))
      invariant_broken("a track without a time per point, or of under two points");
  } catch (const MapError&) {
    // the expected outcome for bad input: a message naming the file
  }
  return 0;
}

#ifdef MAP_FUZZ_STANDALONE_MAIN
#include <filesystem>
#include <fstream>
#include <iterator>

int main(int argc, char** argv) {
  int files = 0;
  for (int i = 1; i < argc; ++i) {
    for (const auto& e : std::filesystem::directory_iterator(argv[i])) {
      std::ifstream in(e.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++files;
    }
  }
  std::printf("drive_file_fuzz: %d inputs, no finding\n", files);
  return files > 0 ? 0 : 1;
}
#endif
