// Camera renderer: rasterises the world through the rig's camera model. Static geometry is
// precomputed (world faces, ground patches, background); per frame, visible patches and objects
// are transformed, clipped at the near plane and filled back to front (painter's algorithm per
// object, faces sorted within). Lens distortion is applied by remapping a larger pinhole canvas.
// An object-id buffer at half resolution gives each object's visible share and visible box; a
// full-resolution id image of what is drawn where can be asked for alongside the colour image.
#pragma once

#include <opencv2/core.hpp>

#include <roadwork/camera_model.h>
#include <roadwork/messages.h>

#include "roadwork_sim/randomise.h"
#include "roadwork_sim/world.h"

namespace roadwork::sim {

struct RenderOptions {
  bool distortion = true;          // apply the rig's distortion coefficients
  double object_range_m = 160.0;   // objects farther away are not drawn
  double scenery_range_m = 260.0;
  double ground_range_m = 260.0;
  double truth_range_m = 120.0;    // objects farther away are not reported in TRUTH_BOXES
  double near_m = 0.3;
  bool antialias = true;           // smooth object edges (colour only)
  // Dataset domain randomisation: mount height, pitch and focal length of this renderer's camera
  // (colour, truth and the model() alike); the identity renders the rig as it is.
  CameraJitter camera;
};

// CameraInfo of the scenario's rig (distortion zeroed when `distortion` is false), with `jitter`
// applied: mount height and fx, fy scaled, pitch offset; principal point and distortion kept.
CameraInfo camera_info(const Rig& rig, bool distortion, const CameraJitter& jitter = {});

class Renderer {
 public:
  Renderer(const World& world, const RenderOptions& options = {});

  const CameraInfo& info() const { return info_; }
  const CameraModel& model() const { return model_; }

  // Renders what the camera sees from vehicle pose `vehicle` at drive time `t` (s); `frame` keys
  // the per-frame noise. `image` (may be null) must be CV_8UC3 of the camera size (it is written,
  // not reallocated, when it already has that size). `truth` (may be null) receives every scenario
  // object in view. The truth is identical whether or not an image is rendered. `ids` (may be
  // null) receives a CV_32SC1 image of the camera size holding, per pixel, the index + 1 into
  // world.objects of the object drawn there (0: ground or sky); it is drawn with the colour
  // image's geometry, without antialiasing, and the distortion remap takes the nearest pixel.
  // Asking for it changes nothing else.
  void render(const Pose2& vehicle, double t, std::uint64_t frame, cv::Mat* image, TruthBoxes* truth,
              cv::Mat* ids = nullptr);

  // Brightness factor applied at drive time t (lighting.brightness with its slow variation).
  double brightness(double t) const;

 private:
  struct Xform {
    Eigen::Matrix3d r;
    Vec3 t;
    Vec3 apply(const Vec3& p) const { return r * p + t; }
  };
  struct Drawn {
    int object = -1;
    double depth = 0.0;
  };

  Xform world_to_camera(const Pose2& vehicle) const;
  // Near-plane clip + pinhole projection into canvas pixels (scaled by `scale`).
  bool project(const std::vector<Vec3>& pts_world, const Xform& x, double scale, std::vector<cv::Point>* out,
               Box* bounds) const;
  bool visible_sphere(const Vec3& c_cam, double r) const;
  void build_background();
  void build_distortion_maps();
  Vec2 canvas_to_image(const Vec2& c) const;
  void build_nearest_map();
  Box canvas_box_to_image(const Box& b) const;

  const World& world_;
  RenderOptions opt_;
  CameraInfo info_;
  CameraModel model_;  // mount and distortion of the real camera
  int canvas_w_ = 0, canvas_h_ = 0;
  double ccx_ = 0.0, ccy_ = 0.0;  // principal point on the canvas
  bool distorted_ = false;
  cv::Mat background_;  // canvas-sized sky + far ground
  cv::Mat map1_, map2_; // canvas -> image remap
  cv::Mat canvas_;
  cv::Mat ids_;          // CV_32S, half-resolution canvas
  cv::Mat id_canvas_;    // CV_32S, canvas-sized object ids (asked for with `ids`)
  cv::Mat nearest_map_;  // canvas -> image remap to the nearest canvas pixel (built when needed)
  cv::Mat solo_;         // CV_8U scratch for one object's own area
  cv::Mat noise_pos_, noise_neg_;
  std::vector<Vec3> frustum_normals_;
  std::vector<int> near_;
  double phase1_ = 0.0, phase2_ = 0.0;
};

}  // namespace roadwork::sim
