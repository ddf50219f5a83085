// world_tool: inspect, generate and convert worlds without ROS.
//   world_tool info WORLD              what the world holds
//   world_tool save-ot WORLD OUT.ot    the world's OctoMap, for octovis
//   world_tool check SET               every world of a set (world_set.h) through the sim's checks
//   world_tool digest SET              a digest of the generated worlds of a set (benchmark suites)
//   world_tool topview WORLD OUT.png   the world from above: floor, what stands in the flight band
//                                      (darker: higher), the starts and their headings
//   world_tool generate [FAMILY:]SEED OUT.yaml
//                                      a generated world as YAML (world.h: the families; rooms
//                                      when no family is given)
//   world_tool snapshot WORLD POSE OUT.png [--camera PRESET] [--small] [--looks N]
//                                      what the camera sees from POSE: RGB beside depth (turbo
//                                      colours up to 20 m, black: nothing within range) and, for a
//                                      preset with a depth camera model (d435), the sensor's image
//                                      (black: no data); --looks N adds N rows of training draws
//                                      (config/appearance/randomized.yaml, the sensor's ranges)
//   world_tool starts WORLD SEED N [--small] [--jitter M] [--yaw-jitter DEG]
//                                      the starts of N validation flights (flight i: the sim's draw i,
//                                      seeded SEED; evaluate.launch's jitter 0.5 m and 20 deg by
//                                      default) as CSV: pose and reach_m, how far the world lets a
//                                      flight get from there (0: it has no end)
//   world_tool reach WORLD SEED N [--first I] [--camera PRESET] [--cap M] [--beam B] [--jitter M] [--yaw-jitter DEG] [--top OUT.png]
//                                      a map-aware reference (sim/reach_planner.h) flies the N
//                                      validation flights of `starts` (from flight I: `--first 3`
//                                      with N = 4 flies flight 3 alone) under a flight's end rules
//                                      (collision, the reward's crash) up to the cap (100 m): as
//                                      CSV, then how far it got (`reach: ...`). Whether long
//                                      flights exist in a world, not a policy a drone could fly;
//                                      --top draws the flights from above.
// WORLD: an embedded name, random:<seed>, a .yaml, .bt or .ot file. POSE: start:I (the world's
// start I) or x,y,z,yaw_deg (map frame, metres and degrees).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/imgproc.hpp>

#include "common/atomic_file.h"
#include "evaluation/plot.h"
#include "sim/camera_preset.h"
#include "sim/reach_planner.h"
#include "sim/simulator.h"

using namespace uav_dqn::sim;

namespace {

StartPose parsePose(const Simulator& sim, const std::string& text) {
  if (text.rfind("start:", 0) == 0) {
    const size_t i = std::stoul(text.substr(6));
    if (i >= sim.starts().size())
      throw std::invalid_argument("pose " + text + ": the world has " + std::to_string(sim.starts().size()) + " starts");
    return sim.starts()[i];
  }
  std::vector<double> v;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) v.push_back(std::stod(item));
  if (v.size() != 4 || !std::isfinite(v[0] + v[1] + v[2] + v[3]))
    throw std::invalid_argument("pose '" + text + "' is not start:I or x,y,z,yaw_deg");
  return StartPose{Eigen::Vector3d(v[0], v[1], v[2]), v[3] * M_PI / 180.0, 0.0};
}

// Depth in turbo colours up to 20 m; black: no depth (nothing within range, or the sensor's no data).
cv::Mat depthColours(const std::vector<float>& depth, int width, int height) {
  cv::Mat grey(height, width, CV_8UC1), coloured;
  for (size_t i = 0; i < depth.size(); ++i)
    grey.data[i] = std::isnan(depth[i]) ? 0 : static_cast<uint8_t>(std::clamp(255.0f * depth[i] / 20.0f, 1.0f, 255.0f));
  cv::applyColorMap(grey, coloured, cv::COLORMAP_TURBO);
  coloured.setTo(cv::Scalar(0, 0, 0), grey == 0);
  return coloured;
}

// One row: the RGB image beside its depth, and where the camera has a depth camera model, beside
// what that sensor publishes (0 = no data, black).
cv::Mat snapshotRow(Simulator& sim) {
  const CameraModel& cam = sim.config().camera;
  const size_t n = static_cast<size_t>(cam.width) * cam.height;
  std::vector<float> depth(n);
  std::vector<uint16_t> mm(n);
  cv::Mat rgb(cam.height, cam.width, CV_8UC3);
  if (sim.config().depth_sensor.enabled)
    sim.renderSensor(mm.data(), depth.data(), rgb.data);
  else
    sim.render(depth.data(), rgb.data);
  cv::Mat bgr, row;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<cv::Mat> parts{bgr, depthColours(depth, cam.width, cam.height)};
  if (sim.config().depth_sensor.enabled) {
    std::vector<float> sensed(n);
    for (size_t i = 0; i < n; ++i) sensed[i] = mm[i] == 0 ? NAN : mm[i] * 1e-3f;
    parts.push_back(depthColours(sensed, cam.width, cam.height));
  }
  cv::hconcat(parts, row);
  return row;
}

// The plots' encoder (evaluation::pngBytes: zlib level 6, about half the bytes of imwrite's default).
void writePng(const cv::Mat& image, const std::string& out) {
  uav_dqn::writeFileAtomically(out, uav_dqn::evaluation::pngBytes(image));
}

int snapshot(const std::string& world, const std::string& dir, const std::string& pose_text, const std::string& out,
             const std::string& camera, int looks) {
  SimConfig cfg;
  const CameraPreset preset = loadCameraPreset(cameraPresetPath(camera));
  cfg.camera = preset.camera;
  cfg.depth_sensor = preset.depth_sensor;
  cfg.depth_sensor_ranges = preset.sensor_ranges;
  cfg.randomization = loadAppearanceRanges(std::string(UAV_DQN_SOURCE_DIR) + "/config/appearance/randomized.yaml");
  cfg.randomization.enabled = false;
  Simulator sim(loadWorld(world, dir), cfg);
  const StartPose pose = parsePose(sim, pose_text);
  sim.resetTo(pose);
  std::vector<cv::Mat> rows{snapshotRow(sim)};
  for (int i = 1; i <= looks; ++i) {  // training's draws: the look, and the depth sensor's noise and holes
    SimConfig c = cfg;
    c.randomization.enabled = true;
    c.depth_sensor_ranges.enabled = c.depth_sensor.enabled;
    c.seed = static_cast<uint64_t>(i);
    Simulator s(sim.world(), c);
    s.resetTo(pose);
    rows.push_back(snapshotRow(s));
  }
  cv::Mat image;
  cv::vconcat(rows, image);
  writePng(image, out);
  if (cfg.depth_sensor.enabled) {
    std::printf("wrote %s (%dx%d: RGB | true depth | the %s depth sensor's image, %d row(s))\n", out.c_str(), image.cols,
                image.rows, camera.c_str(), 1 + looks);
    return 0;
  }
  std::printf("wrote %s (%dx%d: RGB | depth, %d row(s))\n", out.c_str(), image.cols, image.rows, 1 + looks);
  return 0;
}

// A top view: every column of the world drawn from above at `px_per_m`, the floor light, what
// stands in the flight band (0.3 m up to 0.3 m under the ceiling) dark by its height, the starts
// as red dots with a line along their heading.
struct TopView {
  cv::Mat image;
  Eigen::AlignedBox3d bounds;
  double px_per_m = 0.0;
  cv::Point pixel(double x, double y) const {
    return cv::Point(static_cast<int>(std::lround((x - bounds.min().x()) * px_per_m)),
                     image.rows - 1 - static_cast<int>(std::lround((y - bounds.min().y()) * px_per_m)));
  }
};

TopView drawTopView(const Simulator& sim) {
  const Eigen::AlignedBox3d& b = sim.world().bounds;
  const double px_per_m = std::clamp(1200.0 / std::max(b.sizes().x(), b.sizes().y()), 4.0, 60.0);
  const int W = static_cast<int>(b.sizes().x() * px_per_m) + 1, H = static_cast<int>(b.sizes().y() * px_per_m) + 1;
  cv::Mat image(H, W, CV_8UC3, cv::Scalar(40, 40, 40));
  auto pixel = [&](double x, double y) {
    // Rounded, not truncated: two leaves' shared edge (computed from either centre) is one pixel.
    return cv::Point(static_cast<int>(std::lround((x - b.min().x()) * px_per_m)),
                     H - 1 - static_cast<int>(std::lround((y - b.min().y()) * px_per_m)));
  };
  const octomap::ColorOcTree& tree = *sim.world().tree;
  const double top = b.max().z() - 0.3;
  cv::Mat floor_seen(H, W, CV_8UC1, cv::Scalar(0)), height(H, W, CV_32FC1, cv::Scalar(0));
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const double size = it.getSize(), z = it.getZ();
    // The leaf's square, its far edges exclusive (the next leaf's), at least a pixel.
    const cv::Point p0 = pixel(it.getX() - size / 2, it.getY() + size / 2), p1 = pixel(it.getX() + size / 2, it.getY() - size / 2);
    const cv::Rect r = cv::Rect(p0, cv::Point(std::max(p1.x, p0.x + 1), std::max(p1.y, p0.y + 1))) & cv::Rect(0, 0, W, H);
    if (z < 0.3) floor_seen(r).setTo(255);
    else if (z < top) height(r).setTo(cv::Scalar(std::max<double>(z, 0.0)), height(r) < z);
  }
  image.setTo(cv::Scalar(225, 225, 225), floor_seen);
  cv::Mat grey;
  height.convertTo(grey, CV_8UC1, -150.0 / std::max(0.5, top), 170.0);  // higher: darker
  cv::Mat standing = height > 0;
  cv::Mat shade;
  cv::cvtColor(grey, shade, cv::COLOR_GRAY2BGR);
  shade.copyTo(image, standing);
  for (const StartPose& s : sim.starts()) {
    const cv::Point p = pixel(s.position.x(), s.position.y());
    cv::line(image, p, pixel(s.position.x() + std::cos(s.yaw_rad), s.position.y() + std::sin(s.yaw_rad)), cv::Scalar(0, 0, 220), 2);
    cv::circle(image, p, 4, cv::Scalar(0, 0, 220), cv::FILLED);
  }
  cv::putText(image, sim.world().name, {8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 2);
  return TopView{image, b, px_per_m};
}

int topview(const std::string& world, const std::string& dir, const std::string& out) {
  SimConfig cfg;
  cfg.camera.width = 320, cfg.camera.height = 180;
  const Simulator sim(loadWorld(world, dir), cfg);
  const TopView view = drawTopView(sim);
  writePng(view.image, out);
  std::printf("wrote %s (%dx%d, %.1f px/m, %zu starts)\n", out.c_str(), view.image.cols, view.image.rows, view.px_per_m,
              sim.starts().size());
  return 0;
}

int starts(const std::string& world, const std::string& dir, uint64_t seed, int flights, bool small, double jitter_m,
           double jitter_yaw_deg) {
  SimConfig cfg;  // the sim node's defaults, as evaluate.launch starts it
  if (!small) cfg.camera.width = 320, cfg.camera.height = 180;  // config/camera/pedra.yaml: the view check uses it
  cfg.seed = seed;
  cfg.start_jitter_m = jitter_m;
  cfg.start_jitter_yaw_deg = jitter_yaw_deg;
  const Simulator sim(loadWorld(world, dir), cfg);
  std::printf("flight,x_m,y_m,z_m,yaw_deg,reach_m\n");
  for (int i = 0; i < flights; ++i) {
    const StartPose p = sim.drawStart(static_cast<uint64_t>(i));
    std::printf("%d,%.6f,%.6f,%.6f,%.6f,%.6f\n", i, p.position.x(), p.position.y(), p.position.z(),
                p.yaw_rad * 180.0 / M_PI, p.reach_m);
  }
  return 0;
}

int reach(const std::string& world, const std::string& dir, uint64_t seed, int first, int flights, const std::string& camera,
          double jitter_m, double jitter_yaw_deg, PlannerConfig planner, const std::string& top_png) {
  SimConfig cfg;  // the sim node's defaults, as evaluate.launch starts it, with the camera preset
  cfg.camera = loadCameraPreset(cameraPresetPath(camera)).camera;  // the reward judges true depth
  cfg.seed = seed;
  cfg.start_jitter_m = jitter_m;
  cfg.start_jitter_yaw_deg = jitter_yaw_deg;
  ReachPlanner plan(loadWorld(world, dir), cfg, planner);
  TopView view;
  if (!top_png.empty()) view = drawTopView(plan.flightSim());
  std::printf("flight,x_m,y_m,z_m,yaw_deg,planned_steps,distance_m,spread_m,end\n");
  double sum = 0.0, spread = 0.0;
  int successes = 0;
  for (int i = first; i < flights; ++i) {
    const StartPose p = plan.flightSim().drawStart(static_cast<uint64_t>(i));
    const PlannedFlight f = plan.fly(p);
    std::printf("%d,%.6f,%.6f,%.6f,%.6f,%d,%.3f,%.3f,%s\n", i, p.position.x(), p.position.y(), p.position.z(),
                p.yaw_rad * 180.0 / M_PI, f.planned_steps, f.distance_m, f.spread_m, f.end.c_str());
    std::fflush(stdout);
    sum += f.distance_m;
    spread += f.spread_m;
    if (!top_png.empty()) {  // the flight's path, a colour per flight, and its end
      cv::Mat hue(1, 1, CV_8UC3, cv::Scalar((i * 37) % 180, 220, 200)), bgr;
      cv::cvtColor(hue, bgr, cv::COLOR_HSV2BGR);
      const cv::Scalar colour(bgr.data[0], bgr.data[1], bgr.data[2]);
      std::vector<cv::Point> line;
      for (const Eigen::Vector3d& q : f.path) line.push_back(view.pixel(q.x(), q.y()));
      cv::polylines(view.image, line, false, colour, 1, cv::LINE_AA);
      if (f.end != "distance cap") cv::drawMarker(view.image, line.back(), colour, cv::MARKER_TILTED_CROSS, 10, 2);
    }
    successes += f.end == "distance cap";
  }
  const int flown = flights - first;
  std::printf("reach: world=%s camera=%s seed=%llu flights=%d mean_m=%.2f successes=%d mean_spread_m=%.2f cap_m=%.1f beam=%d\n",
              world.c_str(), camera.c_str(), static_cast<unsigned long long>(seed), flown, sum / flown, successes,
              spread / flown,
              planner.distance_cap_m, planner.beam_width);
  if (!top_png.empty()) {
    writePng(view.image, top_png);
    std::fprintf(stderr, "wrote %s: the flights from above (a cross: a flight that ended before the cap)\n", top_png.c_str());
  }
  return 0;
}

double nonNegative(const char* what, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v) || v < 0)
    throw std::invalid_argument(std::string(what) + " '" + text + "' is not a non-negative number");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string usage =
      "usage: world_tool info WORLD | save-ot WORLD OUT.ot | topview WORLD OUT.png | check SET | digest SET | generate [FAMILY:]SEED OUT.yaml |\n"
      "       snapshot WORLD start:I|x,y,z,yaw_deg OUT.png [--camera PRESET] [--small] [--looks N] |\n"
      "       starts WORLD SEED N [--small] [--jitter M] [--yaw-jitter DEG] |\n"
      "       reach WORLD SEED N [--first I] [--camera PRESET] [--cap M] [--beam B] [--jitter M] [--yaw-jitter DEG] [--top OUT.png]   [--worlds DIR]\n";
  std::string dir = std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds";
  std::vector<std::string> args;
  bool small = false;
  std::string camera = "pedra";  // config/camera (snapshot)
  int looks = 0;
  const char *jitter = "0.5", *yaw_jitter = "20";  // evaluate.launch's start_jitter_m, start_jitter_yaw_deg
  std::string top_png;                              // reach --top: the flights drawn from above
  const char *cap = "100", *beam = "64";            // evaluate.launch's distance_cap_m; PlannerConfig's beam
  const char* first = "0";                          // reach --first: the first flight flown
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--worlds" && i + 1 < argc) dir = argv[++i];
    else if (std::string(argv[i]) == "--small") small = true;
    else if (std::string(argv[i]) == "--camera" && i + 1 < argc) camera = argv[++i];
    else if (std::string(argv[i]) == "--looks" && i + 1 < argc) looks = std::atoi(argv[++i]);
    else if (std::string(argv[i]) == "--jitter" && i + 1 < argc) jitter = argv[++i];
    else if (std::string(argv[i]) == "--yaw-jitter" && i + 1 < argc) yaw_jitter = argv[++i];
    else if (std::string(argv[i]) == "--cap" && i + 1 < argc) cap = argv[++i];
    else if (std::string(argv[i]) == "--beam" && i + 1 < argc) beam = argv[++i];
    else if (std::string(argv[i]) == "--first" && i + 1 < argc) first = argv[++i];
    else if (std::string(argv[i]) == "--top" && i + 1 < argc) top_png = argv[++i];
    else args.push_back(argv[i]);
  }
  try {
    if (args.size() == 4 && args[0] == "starts") {
      const double seed = nonNegative("SEED", args[2].c_str()), n = nonNegative("N", args[3].c_str());
      if (seed != std::floor(seed) || seed > 2147483647)  // the sim node's seed is an int
        throw std::invalid_argument("SEED '" + args[2] + "' is not an integer seed in [0, 2147483647]");
      if (n != std::floor(n) || n < 1 || n > 1e6) throw std::invalid_argument("N '" + args[3] + "' is not a count of flights");
      return starts(args[1], dir, static_cast<uint64_t>(seed), static_cast<int>(n), small,
                    nonNegative("--jitter", jitter), nonNegative("--yaw-jitter", yaw_jitter));
    }
    if (args.size() == 4 && args[0] == "reach") {
      const double seed = nonNegative("SEED", args[2].c_str()), n = nonNegative("N", args[3].c_str());
      if (seed != std::floor(seed) || seed > 2147483647)
        throw std::invalid_argument("SEED '" + args[2] + "' is not an integer seed in [0, 2147483647]");
      if (n != std::floor(n) || n < 1 || n > 1e6) throw std::invalid_argument("N '" + args[3] + "' is not a count of flights");
      PlannerConfig planner;
      planner.distance_cap_m = nonNegative("--cap", cap);
      const double b = nonNegative("--beam", beam);
      if (b != std::floor(b)) throw std::invalid_argument(std::string("--beam '") + beam + "' is not a whole number");
      planner.beam_width = static_cast<int>(std::min(b, 1e6));
      const double i0 = nonNegative("--first", first);
      if (i0 != std::floor(i0) || i0 >= n)
        throw std::invalid_argument(std::string("--first '") + first + "' is not a flight of the N = " + args[3] + " (0 to N - 1)");
      return reach(args[1], dir, static_cast<uint64_t>(seed), static_cast<int>(i0), static_cast<int>(n), camera,
                   nonNegative("--jitter", jitter), nonNegative("--yaw-jitter", yaw_jitter), planner, top_png);
    }
    if (args.size() == 4 && args[0] == "snapshot") {
      if (looks < 0 || looks > 16) throw std::invalid_argument("--looks must be in [0, 16]");
      return snapshot(args[1], dir, args[2], args[3], small ? "small" : camera, looks);
    }
    if (args.size() == 3 && args[0] == "topview") return topview(args[1], dir, args[2]);
    if (args.size() == 2 && args[0] == "digest") {
      // What a benchmark suite pins (config/benchmark/suite.yaml).
      const uint64_t h = generatedDigest(WorldSet(args[1]));
      std::printf("%016llx\n", static_cast<unsigned long long>(h));
      return 0;
    }
    if (args.size() == 2 && args[0] == "check") {
      // Every world of the set through the simulator's checks (the sim node's pedra camera).
      SimConfig cfg;
      cfg.camera.width = 320, cfg.camera.height = 180;
      const WorldSet set(args[1]);
      uint64_t refused = 0;
      for (uint64_t i = 0; i < set.size(); ++i) {
        try {
          const Simulator sim(loadWorld(set.at(i), dir), cfg);
          std::printf("%s: ok, %zu starts\n", set.at(i).c_str(), sim.starts().size());
        } catch (const std::exception& e) {
          ++refused;
          std::printf("%s: REFUSED: %s\n", set.at(i).c_str(), e.what());
        }
      }
      std::printf("check: worlds=%llu ok=%llu refused=%llu\n", static_cast<unsigned long long>(set.size()),
                  static_cast<unsigned long long>(set.size() - refused), static_cast<unsigned long long>(refused));
      return refused == 0 ? 0 : 1;
    }
    if (args.size() == 2 && args[0] == "info") {
      SimConfig cfg;
      cfg.camera.width = 320, cfg.camera.height = 180;  // config/camera/pedra.yaml
      cfg.start_min_view_m = 0.0;                       // report the starts, do not refuse them
      Simulator sim(loadWorld(args[1], dir), cfg);
      const World& w = sim.world();
      std::printf("world %s: resolution %.3f m, %zu octree leaves, %zu face rectangles, grid %dx%dx%d, %zu starts\n",
                  w.name.c_str(), w.tree->getResolution(), w.tree->getNumLeafNodes(), sim.mesh().rects.size(),
                  sim.mesh().grid.dims[0], sim.mesh().grid.dims[1], sim.mesh().grid.dims[2], sim.starts().size());
      // Per start (the pedra camera): how far its first frame sees (the reward's central view) and
      // how many of its rays hit nothing within range (holes and unknown space of a scan).
      for (size_t i = 0; i < sim.starts().size(); ++i) {
        const StartPose& p = sim.starts()[i];
        const Simulator::View v = sim.viewFrom(p);
        std::printf("  start %zu: (%.2f, %.2f, %.2f) yaw %.1f deg, reach %.1f m: sees %.2f m ahead, %.1f %% of rays hit "
                    "nothing within %.0f m\n",
                    i, p.position.x(), p.position.y(), p.position.z(), p.yaw_rad * 180.0 / M_PI, p.reach_m, v.view_m,
                    100.0 * v.no_hit_fraction, sim.config().camera.max_range_m);
      }
      return 0;
    }
    if (args.size() == 3 && args[0] == "save-ot") {
      saveOctree(*loadWorld(args[1], dir).tree, args[2]);
      std::printf("saved %s\n", args[2].c_str());
      return 0;
    }
    if (args.size() == 3 && args[0] == "generate") {
      // FAMILY:SEED, or a bare SEED of the rooms family.
      const size_t colon = args[1].find(':');
      const std::string family = colon == std::string::npos ? "rooms" : args[1].substr(0, colon);
      const WorldSpec spec = generateFamily(family, std::stoull(args[1].substr(colon == std::string::npos ? 0 : colon + 1)));
      const std::string tmp = args[2] + ".tmp";
      std::ofstream(tmp) << worldToYaml(spec);
      if (std::rename(tmp.c_str(), args[2].c_str()) != 0) throw WorldError(args[2] + ": cannot write");
      std::printf("wrote %s (%zu solids)\n", args[2].c_str(), spec.solids.size());
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "world_tool: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "%s", usage.c_str());
  return 2;
}
