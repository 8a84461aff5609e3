// acme.match_recorder: the plugin guide's worked node (docs/plugin-guide.md).
#pragma once

#include <roadwork/node.h>
#include <roadwork/output_file.h>

namespace acme {

// Records every matched object of a drive, with its LiDAR contour and the vehicle's pose, as
// JSON lines in the run's output folder.
class MatchRecorder : public roadwork::Node {
 public:
  static void contract(roadwork::Contract& c);
  roadwork::Status open(roadwork::OpenContext& ctx) override;
  roadwork::Status process(roadwork::Context& ctx) override;
  roadwork::Status close(roadwork::Context& ctx) override;

 private:
  roadwork::LineFile out_;
};

}  // namespace acme
