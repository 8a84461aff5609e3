// The library's one exported symbol: the table of its node types.
#include <roadwork/plugin.h>

#include "acme_detections.h"
#include "match_recorder.h"

ROADWORK_PLUGIN("acme_detections", "2.2.0",
                roadwork::node_type<acme::DetectionCsvSource>("acme.detection_csv", roadwork::kind::kSensor,
                                                              "Replays detections from a CSV file"),
                roadwork::node_type<acme::ScoreFilter>("acme.score_filter", roadwork::kind::kDetector,
                                                       "Drops detections below a per-class score"),
                roadwork::node_type<acme::DetectionCsvWriter>("acme.detection_csv_writer", roadwork::kind::kOutput,
                                                              "Writes detections as CSV"),
                roadwork::node_type<acme::MatchRecorder>("acme.match_recorder", roadwork::kind::kOutput,
                                                         "Records matched objects with contours and pose as JSON lines"))
