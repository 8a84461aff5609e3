// Hand-made truth.geojson / roadworks.geojson content for the evaluation tests, in UTM.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <roadwork/messages.h>

namespace eval_test {

using Json = nlohmann::json;

// A temporary folder removed at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

struct Ref {
  roadwork::Vec2 start, end, far;
};

Json utm_point(const roadwork::Vec2& p);
Json truth_site(int id, const std::string& name, const roadwork::Polyline& outline, const Ref& ref);
Json truth_object(int id, const std::string& cls, int site_id, const roadwork::Polyline& footprint);
Json detected_feature(int id, const char* polygon, const roadwork::Polyline& ring, const Ref& ref);
Json collection(const char* kind, const std::vector<Json>& features);

// Axis-aligned rectangle ring, counter-clockwise.
roadwork::Polyline rect(double x0, double y0, double x1, double y1);

void write_text(const std::string& path, const std::string& text);

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};
// Runs `roadwork-eval` from the build folder with the given arguments.
CommandResult run_eval(const std::string& args);

}  // namespace eval_test
