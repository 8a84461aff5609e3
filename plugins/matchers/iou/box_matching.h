// Matching CNN boxes to LiDAR contour boxes (DESIGN §4.4).
//
// The paper's rule, per detection: candidates are contour boxes in the image, within 50 m, with
// IoU > 0.5 and (for panels and cones) not more than 2x the CNN box; among several the one whose
// bottom line is closest to the CNN box's bottom edge wins, not the highest IoU (that favours
// large objects). The Hungarian matcher instead finds the one-to-one assignment of maximum total
// IoU among the same candidates, for comparison.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::matching {

enum class IouKind { kFull, kWidth };
enum class SizeMeasure { kWidth, kArea };
enum class CandidateChoice { kBottomLine, kHighestIou };

struct MatchParams {
  double iou_threshold = 0.5;
  IouKind iou_kind = IouKind::kFull;
  double max_size_ratio = 2.0;               // contour box / CNN box, panels and cones only
  SizeMeasure size_measure = SizeMeasure::kWidth;
  double max_distance = 50.0;                // m from the vehicle origin
  CandidateChoice choice = CandidateChoice::kBottomLine;
  // Width-only IoU ignores rows; the ground line is the one row the LiDAR does measure. With
  // iou_kind width, the contour's ground line (at the box's centre column) must lie within this
  // share of the CNN box's height of its bottom edge, or an object behind the detected one,
  // overlapping it in columns, could match. 0: off.
  double bottom_tolerance = 0.25;
  // The ECU fuses abutting barriers into one long contour while the CNN boxes each element: a
  // barrier box left unmatched joins the contour it lies on, and the union of those boxes is
  // compared with the contour box instead (see group_barrier_boxes below).
  bool group_barriers = true;
  double group_overlap = 0.5;  // share of a barrier box's width that must lie on the contour box
  // IoU a group's union must reach against its contour: stricter than one box's gate, as a long
  // contour behind a row (a wall seen over it) still overlaps half of it.
  double group_iou = 0.7;
  // Where the LiDAR measured an object's height (point clouds; an ECU's lists do not carry it), a
  // box of class c matches no object taller than max_height[c]: a wall seen over a barrier row
  // lines up with the row in the image. Above what a roadwork row holds — a barrier or cone
  // clustered with a 1.6 m panel and its light stays matchable — and below a 2 m wall.
  // Barrier, cone, pass-left panel, pass-right panel (m).
  std::array<double, kNumClasses> max_height{{1.8, 1.8, 2.1, 2.1}};
};

// Whether a measured object height rules out a detection's class.
bool too_tall(const Detection& det, const ContourBox& contour, const MatchParams& p);

bool parse_iou_kind(const std::string& s, IouKind* out);
bool parse_size_measure(const std::string& s, SizeMeasure* out);
bool parse_candidate_choice(const std::string& s, CandidateChoice* out);

double box_iou(const Box& a, const Box& b, IouKind kind);

// Whether the contour box is small enough for the detection's class (barriers always are).
bool size_ok(const Detection& det, const ContourBox& contour, const MatchParams& p);

// Whether (det, contour) may match; `iou` receives the IoU when it is computed.
bool is_candidate(const Detection& det, const ContourBox& contour, const MatchParams& p, double* iou);

// The paper's matcher. A contour may be chosen by several detections (e.g. several CNN boxes on
// one long barrier); each gives a Match.
Matches match_paper(const Detections& dets, const ContourBoxes& contours, const MatchParams& p);

// Barrier boxes not matched one by one: each joins the contour box it overlaps (by at least
// group_overlap of its width) whose ground line passes closest to its bottom edge; where two or
// more boxes join one contour and their union passes group_iou against it, each gets a match.
// With iou_kind width and a bottom tolerance, a contour whose ground line is farther from a box's
// bottom than the tolerance cannot be its home.
// Appends to `out`; `matched[i]` marks detection i as matched already.
void group_barrier_boxes(const Detections& dets, const ContourBoxes& contours, const MatchParams& p,
                         std::vector<char>* matched, Matches* out);

// Vertical distance (px) from (x, y) to the contour's ground line at x (its nearest end when x is
// beyond it); falls back to bottom_y when the line has no points.
double ground_line_gap(const ContourBox& c, double x, double y);

// One-to-one assignment maximising the summed IoU over the candidates (Hungarian method).
Matches match_hungarian(const Detections& dets, const ContourBoxes& contours, const MatchParams& p);

}  // namespace roadwork::matching
