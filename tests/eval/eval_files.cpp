#include "eval_files.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace eval_test {

TempDir::TempDir() {
  std::string tmpl = (std::filesystem::temp_directory_path() / "roadwork_eval_XXXXXX").string();
  path_ = ::mkdtemp(tmpl.data()) ? tmpl : std::string();
}
TempDir::~TempDir() {
  std::error_code ec;
  if (!path_.empty()) std::filesystem::remove_all(path_, ec);
}

Json utm_point(const roadwork::Vec2& p) { return {{"easting", p.x()}, {"northing", p.y()}}; }

static Json closed_ring(const roadwork::Polyline& ring) {
  Json r = Json::array();
  for (const auto& p : ring) r.push_back({p.x(), p.y()});
  r.push_back({ring.front().x(), ring.front().y()});
  return r;
}

Json truth_site(int id, const std::string& name, const roadwork::Polyline& outline, const Ref& ref) {
  return {{"type", "Feature"},
          {"geometry", nullptr},
          {"properties",
           {{"kind", "site"}, {"site_id", id}, {"name", name}, {"site_type", "lane_closure"},
            {"coordinates_utm", closed_ring(outline)}, {"start", utm_point(ref.start)}, {"end", utm_point(ref.end)},
            {"far_corner", utm_point(ref.far)}, {"length_m", 20.0}, {"depth_m", 2.0}}}};
}

Json truth_object(int id, const std::string& cls, int site_id, const roadwork::Polyline& footprint) {
  return {{"type", "Feature"},
          {"geometry", nullptr},
          {"properties",
           {{"kind", "object"}, {"object_id", id}, {"class", cls}, {"class_id", 2},
            {"site_id", site_id < 0 ? Json(nullptr) : Json(site_id)}, {"coordinates_utm", closed_ring(footprint)}}}};
}

Json detected_feature(int id, const char* polygon, const roadwork::Polyline& ring, const Ref& ref) {
  return {{"type", "Feature"},
          {"geometry", nullptr},
          {"properties",
           {{"roadwork_id", id}, {"polygon", polygon}, {"utm_zone", "33N"}, {"epsg", 32633},
            {"coordinates_utm", closed_ring(ring)}, {"length_m", 19.5}, {"depth_m", 2.1}, {"object_count", 3},
            {"start", utm_point(ref.start)}, {"end", utm_point(ref.end)}, {"far_corner", utm_point(ref.far)},
            {"close_reason", "distance"}}}};
}

Json collection(const char* kind, const std::vector<Json>& features) {
  return {{"type", "FeatureCollection"},
          {"roadwork", {{"kind", kind}, {"format_version", 1}, {"utm_zone", "33N"}, {"epsg", 32633}}},
          {"features", features}};
}

roadwork::Polyline rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

static std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CommandResult run_eval(const std::string& args) {
  TempDir tmp;
  const std::string cmd = std::string(ROADWORK_BINARY_DIR) + "/bin/roadwork-eval " + args + " >" + tmp.file("out") +
                          " 2>" + tmp.file("err");
  CommandResult r;
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(tmp.file("out"));
  r.err = slurp(tmp.file("err"));
  return r;
}

}  // namespace eval_test
