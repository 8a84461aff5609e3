// Matching CNN boxes to LiDAR contour boxes (DESIGN §4.4).
//
// The paper's rule, per detection: candidates are contour boxes in the image, within 50 m, with
// IoU > 0.5 and (for panels and cones) not more than 2x the CNN box; among several the one whose
// bottom line is closest to the CNN box's bottom edge wins, not the highest IoU (that favours
// large objects). The Hungarian matcher instead finds the one-to-one assignment of maximum total
// IoU among the same candidates, for comparison.
#pragma once

#include <string>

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
};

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

// One-to-one assignment maximising the summed IoU over the candidates (Hungarian method).
Matches match_hungarian(const Detections& dets, const ContourBoxes& contours, const MatchParams& p);

}  // namespace roadwork::matching
