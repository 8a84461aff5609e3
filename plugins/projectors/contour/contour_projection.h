// LiDAR contours -> contour boxes in the camera image (DESIGN §4.2).
//
// The ECU's contour points lie on the ground (the LUX scanners cannot measure height). Each point
// is moved into the camera frame and projected; the same points lifted to the assumed object
// height (1.60 m: a 1.3 m panel plus a 0.3 m warning light) give the top line; both lines span
// the contour box. Parts of a contour outside the horizontal field of view, below the image or
// behind the near plane are cut off, with a point interpolated where the contour crosses the
// boundary, so a barrier leaving the view still ends at the image edge.
#pragma once

#include <optional>
#include <vector>

#include <roadwork/camera_model.h>
#include <roadwork/messages.h>

namespace roadwork::projection {

struct ProjectionParams {
  double assumed_height = 1.60;  // m, top line above the ground
  double ground_height = 0.0;    // m, z of the contour points in the vehicle frame
  double near_plane = 0.3;       // m, camera depth below which a contour is cut
  // m, widens the contour box on both sides by this much at the object's depth. The ECU's
  // contour is the object at scan height with ~10 cm noise; the CNN box also takes in what
  // stands lower and wider (a panel's foot plate). 0: the paper's box from the points alone.
  double box_margin = 0.0;
};

// A half-space n . p + c >= 0 in the camera frame.
struct ClipPlane {
  Vec3 n{0, 0, 1};
  double c = 0.0;
  double eval(const Vec3& p) const { return n.dot(p) + c; }
};

// Clips an open polyline (camera frame) to the intersection of half-spaces. Crossing points are
// interpolated; the pieces that stay inside are returned in order. `clipped` is set when a point
// was cut or interpolated.
std::vector<Vec3> clip_polyline(const std::vector<Vec3>& line, const std::vector<ClipPlane>& planes,
                                bool* clipped);

class ContourProjector {
 public:
  ContourProjector(const CameraInfo& info, const ProjectionParams& params);

  // Projects a ground contour given in the vehicle frame at the image time. Fills in_image,
  // clipped, box, bottom_px, top_px and bottom_y of `out`; leaves the other fields alone.
  void project(const Polyline& contour_vehicle, ContourBox* out) const;

  const CameraModel& camera() const { return camera_; }
  const std::vector<ClipPlane>& planes() const { return planes_; }

 private:
  CameraModel camera_;
  ProjectionParams params_;
  std::vector<ClipPlane> planes_;  // near, left, right, bottom
  Vec3 up_camera_{0, 0, 0};        // vehicle z axis in the camera frame
};

// One LiDAR scan -> CONTOUR_BOXES. `pose_lidar`: vehicle pose at the scan time (local world).
// `pose_image`: vehicle pose at the camera time, for motion compensation (empty: the contours
// are projected as measured). `projector` may be null (no camera info yet): every box is then
// reported out of the image.
ContourBoxes project_scan(const LidarObjects& scan, const Pose2& pose_lidar,
                          const std::optional<Pose2>& pose_image, const ContourProjector* projector,
                          Timestamp camera_stamp);

}  // namespace roadwork::projection
