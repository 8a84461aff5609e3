// Planar paths made of straight segments and circular arcs (G1 continuous): road reference lines,
// lane centre lines, the ego route. Station s is arc length from the path start; lateral offset d
// is positive to the left of the direction of travel.
#pragma once

#include <vector>

#include <roadwork/messages.h>

namespace roadwork::sim {

struct PathPiece {
  double length = 0.0;
  double curvature = 0.0;  // 1/R, positive turns left, 0 for a straight
};

class Path {
 public:
  Path() = default;
  Path(const Pose2& start, std::vector<PathPiece> pieces);

  double length() const { return length_; }
  const Pose2& start() const { return start_; }
  const std::vector<PathPiece>& pieces() const { return pieces_; }
  bool empty() const { return pieces_.empty(); }

  // Pose at station s; s beyond the ends extrapolates along the end tangents.
  Pose2 pose(double s) const;
  Vec2 point(double s, double d = 0.0) const;
  double curvature(double s) const;
  // Unit tangent and left normal at s.
  Vec2 tangent(double s) const { return pose(s).heading(); }

  // The parallel path at lateral offset d, with stations measured along itself.
  Path offset(double d) const;
  // Station on offset(d) that corresponds to station s of this path.
  double offset_station(double s, double d) const;

  // Nearest point of the path (within [0, length]) to p: station and signed lateral offset.
  // Returns the squared distance to the path (ignoring d's sign).
  double project(const Vec2& p, double* s, double* d) const;

  // Points every `step` metres (arcs subdivided), both ends included.
  Polyline sample(double step, double from = 0.0, double to = -1.0, double d = 0.0) const;

  // Whether the path ends where it starts with the same heading (a loop).
  bool closed(double tolerance = 0.05) const;

 private:
  struct Segment {
    double s0 = 0.0;
    PathPiece piece;
    Pose2 start;
  };
  size_t segment_index(double s) const;
  static Pose2 advance(const Pose2& p, double curvature, double ds);

  Pose2 start_;
  std::vector<PathPiece> pieces_;
  std::vector<Segment> segments_;
  double length_ = 0.0;
};

double wrap_angle(double a);

}  // namespace roadwork::sim
