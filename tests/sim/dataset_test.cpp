// Dataset masks and domain randomisation: masks hold the truth ids of the roadwork objects drawn
// at each pixel and stay inside their boxes; asking for masks or leaving randomisation off renders
// the stock images byte for byte; randomisation is reproducible from the seed, changes the
// pictures, keeps the LiDAR geometry, and a longer focal length makes boxes bigger.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "roadwork_sim/dataset.h"
#include "roadwork_sim/renderer.h"
#include "roadwork_sim/trajectory.h"
#include "sim_test_util.h"

namespace roadwork::sim {
namespace {

namespace fs = std::filesystem;

// Panels, a barrier end row and cones, with distractors and urban scenery that must stay out of
// the masks.
const char* kMixed = R"(name: mixed
seed: 12
lighting: {variation: 0.0, noise: 2.0}
scenery: {style: urban, density: 0.6}
rig: {preset: madeingermany}
roads:
  - {id: main, lanes_right: 2, lanes_left: 0, lane_width: 3.25, sidewalk_right: 3, verge_right: 1, verge_left: 1,
     segments: [{straight: 260}]}
route: {road: main, lane: 2, from: 0, to: 240, speed_kmh: 50}
sites:
  - {name: c, generator: lane_closure, from: 60, length: 40, taper: 10, lights: true, end_row: barrier}
  - {name: k, generator: cone_closure, from: 150, length: 20, taper: 6, spacing: 3}
distractors:
  - {class: parked_car, s: 40, d: -8.0, color: grey}
  - {class: bin, s: 130, d: -8.0}
  - {class: post, s: 115, d: -7.5}
)";

fs::path fresh_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "mixed.yaml") << kMixed;
  return dir;
}

DatasetOptions mixed_options(const fs::path& dir, const std::string& out) {
  DatasetOptions opt;
  opt.out_dir = (dir / out).string();
  opt.scenarios = {(dir / "mixed.yaml").string()};
  opt.speeds_kmh = {50};
  opt.every = 6;
  return opt;
}

void render_or_fail(const DatasetOptions& opt) {
  DatasetStats stats;
  std::string error;
  std::ostringstream log;
  ASSERT_TRUE(render_dataset(opt, &stats, &error, log)) << error;
  ASSERT_GT(stats.labelled, 5);
}

std::vector<nlohmann::json> read_index(const fs::path& out) {
  std::vector<nlohmann::json> recs;
  std::ifstream in(out / "frames.jsonl");
  for (std::string line; std::getline(in, line);) recs.push_back(nlohmann::json::parse(line));
  return recs;
}

std::string file_bytes(const fs::path& p) {
  std::stringstream s;
  s << std::ifstream(p, std::ios::binary).rdbuf();
  return s.str();
}

// Every regular file under `dir`, relative path -> bytes.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = file_bytes(e.path());
  return out;
}

struct Extent {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  int count = 0;
};

// Pixels of `id` in `mask` that lie inside the box [x0, x1) x [y0, y1) grown by `tol`.
int pixels_inside(const cv::Mat& mask, int id, double x0, double y0, double x1, double y1, double tol) {
  int n = 0;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      n += mask.at<std::uint16_t>(y, x) == id && x >= x0 - tol && y >= y0 - tol && x + 1 <= x1 + tol && y + 1 <= y1 + tol;
  return n;
}

bool labelled(const nlohmann::json& t, const DatasetOptions& opt) {
  const auto& b = t["box"];
  const double w = b[2].get<double>() - b[0].get<double>(), h = b[3].get<double>() - b[1].get<double>();
  return t["class_id"].get<int>() >= 0 && t["distance"].get<double>() <= opt.max_distance_m &&
         t["visible_fraction"].get<double>() * t["in_view_fraction"].get<double>() >= opt.min_visible &&
         w >= opt.min_box_px && h >= opt.min_box_px;
}

std::map<int, Extent> mask_extents(const cv::Mat& mask) {
  std::map<int, Extent> out;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const int v = mask.at<std::uint16_t>(y, x);
      if (!v) continue;
      Extent& e = out[v];
      e.x0 = std::min(e.x0, x), e.x1 = std::max(e.x1, x);
      e.y0 = std::min(e.y0, y), e.y1 = std::max(e.y1, y);
      ++e.count;
    }
  return out;
}

// The mask is drawn at the camera's resolution, the truth's visible box measured on the
// renderer's half-resolution id buffer: a labelled object's mask lies within its box (give or
// take `tol_px`: two camera pixels and the resize's rounding); of a far, mostly hidden one a
// sliver finer than the half-resolution buffer (a foot under a panel) may show beside it.
void check_masks(const fs::path& out, const DatasetOptions& opt, double tol_px) {
  int frames = 0, masked_objects = 0, labelled_checked = 0;
  long pixels = 0, pixels_in_box = 0;
  for (const auto& rec : read_index(out)) {
    ++frames;
    ASSERT_TRUE(rec.contains("mask")) << rec["name"];
    const cv::Mat mask = cv::imread((out / rec["mask"].get<std::string>()).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(mask.empty()) << rec["mask"];
    ASSERT_EQ(mask.type(), CV_16UC1);
    const int iw = rec["image_width"], ih = rec["image_height"];
    ASSERT_EQ(mask.cols, iw);
    ASSERT_EQ(mask.rows, ih);
    const double sx = iw / rec["truth_image_width"].get<double>(), sy = ih / rec["truth_image_height"].get<double>();
    std::map<int, nlohmann::json> truth;
    for (const auto& t : rec["truth"]) truth[t["object_id"].get<int>()] = t;
    const auto extents = mask_extents(mask);
    for (const auto& [id, e] : extents) {
      ++masked_objects;
      ASSERT_TRUE(truth.count(id)) << rec["name"] << ": mask id " << id << " is not in the frame's truth";
      const auto& t = truth[id];
      EXPECT_GE(t["class_id"].get<int>(), 0) << rec["name"] << ": " << t["kind"] << " in the mask";
      const auto& b = t["box"];
      // Pixel x covers [x, x + 1) of the output image.
      const int inside = pixels_inside(mask, id, b[0].get<double>() * sx, b[1].get<double>() * sy,
                                       b[2].get<double>() * sx, b[3].get<double>() * sy, tol_px);
      if (labelled(t, opt)) {
        EXPECT_EQ(inside, e.count) << rec["name"] << ": labelled object " << id << " has mask pixels beyond its box";
      }
      pixels += e.count;
      pixels_in_box += inside;
    }
    // Every object the labels box shows up in the mask, and its mask fills the label box.
    for (const auto& [id, t] : truth) {
      const auto& b = t["box"];
      const double w = b[2].get<double>() - b[0].get<double>(), h = b[3].get<double>() - b[1].get<double>();
      if (!labelled(t, opt) || w * sx < 6 || h * sy < 6) continue;
      ++labelled_checked;
      ASSERT_TRUE(extents.count(id)) << rec["name"] << ": labelled object " << id << " has no mask pixels";
      const Extent& e = extents.at(id);
      const double ew = e.x1 + 1 - e.x0, eh = e.y1 + 1 - e.y0;
      EXPECT_GT(ew, 0.6 * w * sx) << rec["name"] << " id " << id;
      EXPECT_GT(eh, 0.6 * h * sy) << rec["name"] << " id " << id;
    }
  }
  EXPECT_GT(frames, 20);
  EXPECT_GT(masked_objects, 50);
  EXPECT_GT(static_cast<double>(pixels_in_box), 0.999 * static_cast<double>(pixels));
  EXPECT_GT(labelled_checked, 30);
}

TEST(DatasetMasks, HoldTheTruthIdsOfRoadworkObjectsInsideTheirBoxes) {
  const auto dir = fresh_dir("roadwork_sim_masks_test");
  DatasetOptions opt = mixed_options(dir, "small");
  opt.masks = true;
  render_or_fail(opt);
  check_masks(dir / "small", opt, 2.0);
  // At the camera's size too (no resize: the renderer's id image as it is).
  opt.out_dir = (dir / "full").string();
  opt.width = opt.height = 0;
  render_or_fail(opt);
  check_masks(dir / "full", opt, 2.5);
}

TEST(DatasetMasks, LabelsBoxTheMasksOfTheSameFrame) {
  const auto dir = fresh_dir("roadwork_sim_masks_label_test");
  DatasetOptions opt = mixed_options(dir, "out");
  opt.masks = true;
  render_or_fail(opt);
  int matched = 0;
  for (const auto& e : fs::directory_iterator(dir / "out" / "labels")) {
    const cv::Mat mask = cv::imread((dir / "out" / "masks" / (e.path().stem().string() + ".png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(mask.empty()) << e.path();
    const auto extents = mask_extents(mask);
    std::ifstream in(e.path());
    int cls;
    double cx, cy, bw, bh;
    while (in >> cls >> cx >> cy >> bw >> bh) {
      const double x0 = (cx - bw / 2) * mask.cols, x1 = (cx + bw / 2) * mask.cols;
      const double y0 = (cy - bh / 2) * mask.rows, y1 = (cy + bh / 2) * mask.rows;
      if (x1 - x0 < 6 || y1 - y0 < 6) continue;
      // The mask whose extent agrees best with the label box.
      double best = 0.0;
      for (const auto& [id, m] : extents) {
        const double ix = std::min(x1, m.x1 + 1.0) - std::max(x0, double(m.x0));
        const double iy = std::min(y1, m.y1 + 1.0) - std::max(y0, double(m.y0));
        if (ix <= 0 || iy <= 0) continue;
        const double inter = ix * iy;
        const double uni = (x1 - x0) * (y1 - y0) + (m.x1 + 1.0 - m.x0) * (m.y1 + 1.0 - m.y0) - inter;
        best = std::max(best, inter / uni);
      }
      EXPECT_GT(best, 0.6) << e.path().stem() << ": label " << cls << " " << cx << " " << cy;
      ++matched;
    }
  }
  EXPECT_GT(matched, 30);
}

TEST(DatasetMasks, IdsMustFitSixteenBits) {
  World w;
  w.objects.resize(2);
  w.objects[0].id = 65535;
  w.objects[0].kind = ObjectKind::kBarrier;
  w.objects[0].class_id = kBarrier;
  w.objects[1].id = 70000;
  w.objects[1].kind = ObjectKind::kTrafficCone;
  w.objects[1].class_id = kTrafficCone;
  cv::Mat ids(2, 2, CV_32SC1, cv::Scalar(0));
  ids.at<int>(0, 0) = 1;
  ids.at<int>(1, 1) = 2;
  cv::Mat mask;
  std::string error;
  ASSERT_TRUE(roadwork_id_mask(w, ids, {65535}, &mask, &error)) << error;
  EXPECT_EQ(mask.at<std::uint16_t>(0, 0), 65535);
  EXPECT_EQ(mask.at<std::uint16_t>(1, 1), 0) << "not in the truth: not in the mask";
  EXPECT_FALSE(roadwork_id_mask(w, ids, {65535, 70000}, &mask, &error));
  EXPECT_NE(error.find("70000"), std::string::npos) << error;
  EXPECT_NE(error.find("65535"), std::string::npos) << error;
}

// Asking for masks, or for the id image, renders the same pictures.
TEST(DatasetDefaults, MasksAndIdImageChangeNoPixel) {
  const auto dir = fresh_dir("roadwork_sim_masks_defaults_test");
  DatasetOptions opt = mixed_options(dir, "plain");
  render_or_fail(opt);
  opt.out_dir = (dir / "masked").string();
  opt.masks = true;
  render_or_fail(opt);
  const auto plain = tree(dir / "plain"), masked = tree(dir / "masked");
  int images = 0;
  for (const auto& [path, bytes] : plain) {
    if (path == "frames.jsonl") continue;
    ASSERT_TRUE(masked.count(path)) << path;
    EXPECT_TRUE(masked.at(path) == bytes) << path;
    images += path.rfind("images/", 0) == 0;
  }
  EXPECT_GT(images, 20);

  auto w = testing::world_from_text(kMixed);
  ASSERT_TRUE(w);
  Renderer a(*w), b(*w);
  RenderOptions identity;
  identity.camera = CameraJitter{};
  Renderer c(*w, identity);
  const Trajectory traj(w->route);
  for (double t : {3.0, 6.5, 9.0}) {
    cv::Mat ia, ib, ic, ids;
    TruthBoxes ta, tb;
    a.render(traj.at(t).pose, t, 7, &ia, &ta);
    b.render(traj.at(t).pose, t, 7, &ib, &tb, &ids);
    c.render(traj.at(t).pose, t, 7, &ic, nullptr);
    ASSERT_EQ(ia.size(), ib.size());
    EXPECT_EQ(std::memcmp(ia.data, ib.data, ia.total() * ia.elemSize()), 0) << t;
    EXPECT_EQ(std::memcmp(ia.data, ic.data, ia.total() * ia.elemSize()), 0) << t;
    ASSERT_EQ(ta.items.size(), tb.items.size());
    for (size_t i = 0; i < ta.items.size(); ++i) {
      EXPECT_EQ(ta.items[i].object_id, tb.items[i].object_id);
      EXPECT_EQ(std::memcmp(&ta.items[i].box, &tb.items[i].box, sizeof(Box)), 0);
    }
    ASSERT_EQ(ids.type(), CV_32SC1);
    ASSERT_EQ(ids.size(), ia.size());
    double lo, hi;
    cv::minMaxLoc(ids, &lo, &hi);
    EXPECT_GE(lo, 0);
    EXPECT_LE(hi, static_cast<double>(w->objects.size()));
    EXPECT_GT(hi, 0);
  }
}

TEST(Randomise, OffBuildsTheStockWorld) {
  auto stock = testing::world_from_text(kMixed);
  BuildOptions bo;
  bo.randomise.camera = true;  // the camera draw is the dataset renderer's, never the world's
  auto same = testing::world_from_text(kMixed, bo);
  ASSERT_TRUE(stock && same);
  EXPECT_EQ(std::memcmp(&stock->rig.camera.position, &same->rig.camera.position, sizeof(Vec3)), 0);
  EXPECT_EQ(stock->rig.camera.fx, same->rig.camera.fx);
  ASSERT_EQ(stock->objects.size(), same->objects.size());
  for (size_t i = 0; i < stock->objects.size(); ++i) {
    EXPECT_FALSE(stock->objects[i].appearance);
    EXPECT_FALSE(same->objects[i].appearance);
    for (const auto& f : stock->objects[i].model.faces) {
      EXPECT_EQ(f.retro, 1.0);
      for (const auto& d : f.decals) EXPECT_EQ(d.retro, 1.0);
    }
  }
}

TEST(Randomise, MaterialsVaryPerDeviceAndKeepTheGeometry) {
  BuildOptions bo;
  bo.variation_seed = 17;
  bo.randomise.materials = true;
  auto stock = testing::world_from_text(kMixed);
  auto rand = testing::world_from_text(kMixed, bo);
  ASSERT_TRUE(stock && rand);
  ASSERT_EQ(stock->objects.size(), rand->objects.size());
  std::set<int> reds, whites, stripes;
  int devices = 0, retro_faces = 0;
  for (size_t i = 0; i < rand->objects.size(); ++i) {
    const WorldObject &s = stock->objects[i], &r = rand->objects[i];
    ASSERT_EQ(s.kind, r.kind);
    // What the LiDAR sees and where things stand stays as it is.
    ASSERT_EQ(s.model.solids.size(), r.model.solids.size());
    for (size_t k = 0; k < s.model.solids.size(); ++k)
      EXPECT_EQ(std::memcmp(s.model.solids[k].footprint.data(), r.model.solids[k].footprint.data(),
                            s.model.solids[k].footprint.size() * sizeof(Vec2)), 0);
    EXPECT_EQ(s.model.height, r.model.height);
    if (r.class_id < 0) {
      EXPECT_FALSE(r.appearance) << object_kind_name(r.kind);
      ASSERT_EQ(s.model.faces.size(), r.model.faces.size());
      for (size_t k = 0; k < s.model.faces.size(); ++k) {
        EXPECT_EQ(s.model.faces[k].color.r, r.model.faces[k].color.r);
        EXPECT_EQ(s.model.faces[k].color.g, r.model.faces[k].color.g);
        EXPECT_EQ(s.model.faces[k].color.b, r.model.faces[k].color.b);
      }
      continue;
    }
    ASSERT_TRUE(r.appearance) << object_kind_name(r.kind);
    ++devices;
    const DeviceAppearance& a = *r.appearance;
    EXPECT_GE(a.stripe_scale, 0.8);
    EXPECT_LE(a.stripe_scale, 1.2);
    EXPECT_GE(a.wear, 0.0);
    EXPECT_LE(a.wear, 0.35);
    EXPECT_GE(a.retro_gain, 1.0);
    EXPECT_LE(a.retro_gain, 1.3);
    EXPECT_GE(a.white.g, 200);
    EXPECT_LE(a.white.g, 245);
    EXPECT_GT(a.red.r, 150);
    EXPECT_LT(std::max(a.red.g, a.red.b), 70);
    EXPECT_GT(a.orange.r, 200);
    EXPECT_LT(a.orange.b, 80);
    reds.insert(a.red.r * 65536 + a.red.g * 256 + a.red.b);
    whites.insert(a.white.g);
    stripes.insert(static_cast<int>(a.stripe_scale * 1000));
    for (const auto& f : r.model.faces) retro_faces += f.retro > 1.0;
  }
  EXPECT_GT(devices, 12);
  EXPECT_GT(reds.size(), static_cast<size_t>(devices / 2)) << "every device its own red";
  EXPECT_GT(whites.size(), 10u);
  EXPECT_GT(stripes.size(), static_cast<size_t>(devices / 2));
  EXPECT_GT(retro_faces, devices);
  // The same seed draws the same looks; another draws others.
  auto again = testing::world_from_text(kMixed, bo);
  bo.variation_seed = 18;
  auto other = testing::world_from_text(kMixed, bo);
  ASSERT_TRUE(again && other);
  int differ = 0;
  for (size_t i = 0; i < rand->objects.size(); ++i) {
    if (!rand->objects[i].appearance) continue;
    EXPECT_EQ(rand->objects[i].appearance->wear, again->objects[i].appearance->wear);
    differ += rand->objects[i].appearance->wear != other->objects[i].appearance->wear;
  }
  EXPECT_EQ(differ, devices);
}

// Retroreflective sheeting brightens a panel that faces the camera and leaves one turned away.
TEST(Randomise, SheetingShinesOnlyTowardsTheCamera) {
  for (const double yaw : {0.0, 60.0}) {
    std::ostringstream extra;
    extra << "distractors:\n  - {class: panel_pass_left, s: 22, d: -4.5, yaw_deg: " << yaw << "}\n";
    auto w = testing::world_from_text(testing::straight_road(extra.str()));
    ASSERT_TRUE(w);
    const Trajectory traj(w->route);
    cv::Mat stock, shiny;
    TruthBoxes truth;
    Renderer(*w).render(traj.at(0.0).pose, 0.0, 0, &stock, &truth);
    for (auto& o : w->objects)
      for (auto& f : o.model.faces)
        if (!f.decals.empty()) {  // the striped front
          f.retro = 1.3;
          for (auto& d : f.decals) d.retro = 1.3;
        }
    Renderer(*w).render(traj.at(0.0).pose, 0.0, 0, &shiny, nullptr);
    ASSERT_EQ(truth.items.size(), 1u);
    const Box& b = truth.items[0].box;
    const cv::Rect roi(cv::Point(static_cast<int>(b.x0), static_cast<int>(b.y0)),
                       cv::Point(static_cast<int>(b.x1), static_cast<int>(b.y1)));
    const cv::Scalar ms = cv::mean(stock(roi)), mr = cv::mean(shiny(roi));
    const double s = ms[0] + ms[1] + ms[2], r = mr[0] + mr[1] + mr[2];
    if (yaw == 0.0)
      EXPECT_GT(r, 1.08 * s) << "head-on: the sheeting shines";
    else
      EXPECT_EQ(cv::norm(stock, shiny, cv::NORM_INF), 0.0) << "turned away: no change";
  }
}

TEST(Randomise, CameraJitterScalesTheRigAndKeepsThePrincipalPoint) {
  Rig rig;
  CameraJitter j;
  j.height_scale = 1.2;
  j.pitch_deg = -1.0;
  j.focal_scale = 1.5;
  const CameraInfo a = camera_info(rig, true), b = camera_info(rig, true, j);
  EXPECT_DOUBLE_EQ(b.fx, 1.5 * a.fx);
  EXPECT_DOUBLE_EQ(b.fy, 1.5 * a.fy);
  EXPECT_EQ(b.cx, a.cx);
  EXPECT_EQ(b.cy, a.cy);
  EXPECT_DOUBLE_EQ(b.position.z(), 1.2 * a.position.z());
  EXPECT_EQ(b.position.x(), a.position.x());
  EXPECT_NEAR(b.pitch - a.pitch, -1.0 * kDegToRad, 1e-12);
  EXPECT_EQ(b.distortion, a.distortion);
  RandomiseOptions ro;
  EXPECT_TRUE(draw_camera_jitter(ro, 5).identity()) << "camera randomisation off";
  ro.camera = true;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const CameraJitter d = draw_camera_jitter(ro, seed);
    EXPECT_GE(d.height_scale, 0.85);
    EXPECT_LE(d.height_scale, 1.25);
    EXPECT_GE(d.pitch_deg, -1.5);
    EXPECT_LE(d.pitch_deg, 1.5);
    EXPECT_GE(d.focal_scale, 0.9);
    EXPECT_LE(d.focal_scale, 1.8);
  }
}

TEST(Randomise, SameSeedSameBytesAndAnotherPicture) {
  const auto dir = fresh_dir("roadwork_sim_randomise_test");
  DatasetOptions opt = mixed_options(dir, "a");
  opt.speeds_kmh = {50, 80};
  opt.every = 12;
  opt.seed = 3;
  opt.masks = true;
  opt.randomise.camera = opt.randomise.materials = true;
  render_or_fail(opt);
  opt.out_dir = (dir / "b").string();
  render_or_fail(opt);
  EXPECT_TRUE(tree(dir / "a") == tree(dir / "b")) << "same seed, same bytes";
  opt.out_dir = (dir / "stock").string();
  opt.randomise = RandomiseOptions{};
  render_or_fail(opt);

  // The same frames, other pictures.
  const auto rand = tree(dir / "a"), stock = tree(dir / "stock");
  int images = 0, changed = 0;
  for (const auto& [path, bytes] : stock) {
    if (path.rfind("images/", 0) != 0) continue;
    ++images;
    ASSERT_TRUE(rand.count(path)) << path;
    changed += rand.at(path) != bytes;
  }
  EXPECT_GT(images, 20);
  EXPECT_EQ(changed, images);
  // The index says what was drawn, per drive and per device.
  std::map<double, std::set<double>> focal;  // speed -> focal scales seen
  for (const auto& rec : read_index(dir / "a")) {
    ASSERT_TRUE(rec.contains("camera")) << rec["name"];
    const auto& c = rec["camera"];
    focal[rec["speed_kmh"].get<double>()].insert(c["focal_scale"].get<double>());
    EXPECT_GE(c["height_scale"].get<double>(), 0.85);
    EXPECT_LE(c["height_scale"].get<double>(), 1.25);
    EXPECT_NEAR(c["fx"].get<double>(), 1580.0 * c["focal_scale"].get<double>(), 1e-6);
    for (const auto& t : rec["truth"]) EXPECT_EQ(t.contains("appearance"), t["class_id"].get<int>() >= 0) << t.dump();
  }
  ASSERT_EQ(focal.size(), 2u);
  EXPECT_EQ(focal[50].size(), 1u) << "one draw per drive";
  EXPECT_EQ(focal[80].size(), 1u);
  EXPECT_NE(*focal[50].begin(), *focal[80].begin()) << "each drive its own draw";
  for (const auto& rec : read_index(dir / "stock")) EXPECT_FALSE(rec.contains("camera"));
}

// Box heights of roadwork objects seen whole in both sets, by frame and object.
std::vector<std::pair<double, double>> matched_heights(const fs::path& a, const fs::path& b) {
  std::map<std::pair<std::string, int>, double> ha;
  auto whole = [](const nlohmann::json& t) {
    return t["class_id"].get<int>() >= 0 && t["visible_fraction"].get<double>() > 0.99 &&
           t["in_view_fraction"].get<double>() > 0.99;
  };
  for (const auto& rec : read_index(a))
    for (const auto& t : rec["truth"])
      if (whole(t)) ha[{rec["name"], t["object_id"]}] = t["box"][3].get<double>() - t["box"][1].get<double>();
  std::vector<std::pair<double, double>> out;
  for (const auto& rec : read_index(b))
    for (const auto& t : rec["truth"]) {
      const auto it = ha.find({rec["name"], t["object_id"]});
      if (it != ha.end() && whole(t) && it->second >= 10)
        out.emplace_back(it->second, t["box"][3].get<double>() - t["box"][1].get<double>());
    }
  return out;
}

double mean_label_height(const fs::path& out) {
  double sum = 0;
  int n = 0;
  for (const auto& e : fs::directory_iterator(out / "labels")) {
    std::ifstream in(e.path());
    int cls;
    double cx, cy, bw, bh;
    while (in >> cls >> cx >> cy >> bw >> bh) sum += bh, ++n;
  }
  return n ? sum / n : 0.0;
}

TEST(Randomise, LongerFocalLengthMakesBoxesBigger) {
  const auto dir = fresh_dir("roadwork_sim_focal_test");
  DatasetOptions opt = mixed_options(dir, "stock");
  opt.speeds_kmh = {30, 50, 80};
  opt.every = 8;
  render_or_fail(opt);
  // Focal length alone, fixed at 1.5 x: the same objects come out 1.5 x as tall.
  opt.out_dir = (dir / "tele").string();
  opt.randomise.camera = true;
  opt.randomise.height_scale = {1.0, 1.0};
  opt.randomise.pitch_deg = {0.0, 0.0};
  opt.randomise.focal_scale = {1.5, 1.5};
  render_or_fail(opt);
  const auto pairs = matched_heights(dir / "stock", dir / "tele");
  ASSERT_GT(pairs.size(), 50u);
  double ratio = 0;
  for (const auto& [s, t] : pairs) ratio += t / s;
  ratio /= static_cast<double>(pairs.size());
  EXPECT_NEAR(ratio, 1.5, 0.1);
  // The stock ranges: labels are taller on average.
  opt.out_dir = (dir / "random").string();
  opt.randomise = RandomiseOptions{};
  opt.randomise.camera = opt.randomise.materials = true;
  render_or_fail(opt);
  EXPECT_GT(mean_label_height(dir / "random"), 1.1 * mean_label_height(dir / "stock"));
}

}  // namespace
}  // namespace roadwork::sim
