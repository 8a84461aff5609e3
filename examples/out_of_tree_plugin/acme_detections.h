// The nodes of the ACME plugin, declared for the plugin and its unit test.
#pragma once

#include <string>
#include <vector>

#include <roadwork/messages.h>
#include <roadwork/node.h>
#include <roadwork/output_file.h>

namespace acme {

// Replays detections of another system from a CSV file:
//   t_s,class,score,x0,y0,x1,y1   (one detection per line, '#' comments; lines sorted by time)
// Each distinct time becomes one DETECTIONS packet.
class DetectionCsvSource : public roadwork::Node {
 public:
  static void contract(roadwork::Contract& c);
  roadwork::Status open(roadwork::OpenContext& ctx) override;
  roadwork::Status process(roadwork::Context& ctx) override;

 private:
  struct Row {
    roadwork::Timestamp t;
    roadwork::Detection d;
  };
  std::vector<Row> rows_;
  size_t next_ = 0;
};

// Drops detections below a per-class score; keeps the rest unchanged.
class ScoreFilter : public roadwork::Node {
 public:
  static void contract(roadwork::Contract& c);
  roadwork::Status open(roadwork::OpenContext& ctx) override;
  roadwork::Status process(roadwork::Context& ctx) override;

 private:
  std::vector<double> min_score_;
};

// Writes detections as CSV into the run's output folder, line by line (a killed run keeps every
// line written).
class DetectionCsvWriter : public roadwork::Node {
 public:
  static void contract(roadwork::Contract& c);
  roadwork::Status open(roadwork::OpenContext& ctx) override;
  roadwork::Status process(roadwork::Context& ctx) override;
  roadwork::Status close(roadwork::Context& ctx) override;

 private:
  roadwork::LineFile out_;
};

}  // namespace acme
