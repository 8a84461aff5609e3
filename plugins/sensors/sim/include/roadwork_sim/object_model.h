// Object models with their real shapes and colours: the solids the LiDAR ray-casts (convex
// footprint prisms) and the coloured faces the camera renders, both built from one description so
// that what the camera shows and what the LiDAR hits always agree.
//
// Vertical panels (Leitbaken): the red/white stripes fall towards the side on which traffic passes,
// as seen by the approaching driver: `panel_pass_right` stripes run from upper left to lower right,
// `panel_pass_left` stripes from upper right to lower left.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <roadwork/messages.h>

namespace roadwork::sim {

enum class ObjectKind {
  kUnknown = -1,
  kBarrier,
  kTrafficCone,
  kPanelPassLeft,
  kPanelPassRight,
  kWall,
  kParkedCar,
  kPole,
  kPost,
  kBin,
  kBuilding,  // scenery
  kTree,      // scenery
};

ObjectKind object_kind_from_name(const std::string& name);  // accepts aliases: cone, panel_left, ...
const char* object_kind_name(ObjectKind k);
std::vector<std::string> object_kind_names();  // placeable names
std::vector<std::string> color_names();
int object_class_id(ObjectKind k);  // ObjectClass for roadwork objects, -1 otherwise
bool is_panel_kind(ObjectKind k);
bool is_roadwork_kind(ObjectKind k);
bool is_scenery_kind(ObjectKind k);

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};

// A vertical prism: convex counter-clockwise footprint (world frame) between two heights.
struct Solid {
  Polyline footprint;
  double z0 = 0.0, z1 = 0.0;
};

// A planar convex polygon in the world frame with its colour. Decals are coplanar polygons drawn
// right after their face (stripes, windows); they share the face's visibility. `retro` > 1 marks
// retroreflective sheeting (randomised devices only): the renderer brightens it by up to that
// factor while the face looks at the camera.
struct Face {
  std::vector<Vec3> points;  // counter-clockwise seen from the side the normal points to
  Vec3 normal{0, 0, 1};
  Rgb color;
  bool two_sided = false;  // thin boards: visible from both sides
  double retro = 1.0;
  struct Decal {
    std::vector<Vec3> points;
    Rgb color;
    double retro = 1.0;
  };
  std::vector<Decal> decals;
};

// The look of one roadwork device drawn for domain randomisation (`render-dataset --randomise`).
// Colours are the unlit sheeting colours; the world's lighting shades them like any other.
struct DeviceAppearance {
  Rgb red{200, 16, 30};        // traffic red (RAL 3020) of barrier blocks and panel stripes
  Rgb white{240, 240, 236};    // white sheeting and boards
  Rgb orange{245, 100, 15};    // cone body
  double stripe_scale = 1.0;   // panel stripe bands, cone sleeves and barrier blocks are this much wider
  double wear = 0.0;           // largest share a face or decal is dulled towards brown-grey dirt
  double retro_gain = 1.0;     // brightness factor of the sheeting seen head-on
  std::uint64_t wear_seed = 0; // per face and decal wear draws
};

// Draws a device's appearance from `seed` (one per object and drive): red hue +-8 degrees and
// value +-8 %, white 200-245 with a slight warm or cool cast, orange hue +-6 degrees with 70-100 %
// saturation, stripes 0.8-1.2 x, wear 0-0.35, retroreflection 1.0-1.3 x.
DeviceAppearance draw_device_appearance(std::uint64_t seed);

// Dimensions of a placed object; zeros mean the class default.
struct ObjectShape {
  double length = 0.0;  // along the object's x (road direction for road-aligned objects)
  double width = 0.0;
  double height = 0.0;
  bool light = false;
  std::string color;
};

struct ObjectModel {
  std::vector<Solid> solids;
  std::vector<Face> faces;
  Polyline footprint;  // ground truth footprint: hull of the parts that stand above the ground
  double height = 0.0;
  double length = 0.0, width = 0.0;  // resolved dimensions
};

// Height below which parts (feet, base plates) are not part of the ground-truth footprint: the
// LUX ECU labels echoes that low as ground (EcuParams::ground_filter_m is the same by default).
constexpr double kFootprintClearance = 0.10;

// Builds the model of `kind` at `pose` (object x axis along pose.yaw). `variant` seeds colour and
// detail variation (car colour, building facade). `appearance` (roadwork devices only; null: the
// stock look) gives the device its randomised colours, wear, sheeting and stripe widths.
ObjectModel build_object_model(ObjectKind kind, const Pose2& pose, const ObjectShape& shape, std::uint64_t variant,
                               const DeviceAppearance* appearance = nullptr);

// Default length of an object of this kind along its x axis (for rows and validation).
double default_length(ObjectKind kind);
double default_width(ObjectKind kind);

}  // namespace roadwork::sim
