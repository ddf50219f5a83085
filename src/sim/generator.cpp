// The seeded generator of indoor worlds (world.h: GeneratorConfig, generateWorld).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "sim/world.h"
#include "sim/world_detail.h"

namespace uav_dqn::sim {

void detail::addMaterials(WorldSpec& w, Rng& rng) {
  const Rgb palette[] = {{196, 180, 150}, {150, 170, 190}, {200, 150, 130}, {160, 190, 150},
                         {210, 200, 170}, {120, 140, 170}, {190, 160, 190}, {170, 170, 170}};
  auto pick = [&]() { return palette[rng.integer(0, 7)]; };
  w.materials.push_back({"wall", Material{pick(), {90, 90, 90}, Texture::kBricks, rng.uniform(0.4, 0.8), 0.05}});
  w.materials.push_back({"floor", Material{{150, 120, 90}, {100, 80, 60}, Texture::kChecker, 0.5, 0.05}});
  w.materials.push_back({"ceiling", Material{{235, 235, 230}, {200, 200, 200}, Texture::kPlain, 0.5, 0.03}});
  w.materials.push_back({"fabric", Material{pick(), {60, 60, 80}, Texture::kNoise, 0.2, 0.08}});
  w.materials.push_back({"wood", Material{{140, 95, 55}, {110, 70, 40}, Texture::kStripes, 0.15, 0.05}});
  w.materials.push_back({"metal", Material{{180, 185, 190}, {120, 125, 130}, Texture::kStripes, 0.3, 0.04}});
}

namespace {

using detail::addBox;
using detail::addCylinder;
using detail::Rng;

struct Room {
  double x0, y0, x1, y1;
};

// A wall segment along x (horizontal=true, at y = c) or along y (at x = c), from a to b, with an
// optional door centred at `door` (NaN: none).
void addWall(WorldSpec& w, const GeneratorConfig& g, bool along_x, double c, double a, double b, double door,
             const std::string& material) {
  const double t = g.wall_thickness_m / 2;
  auto seg = [&](double s0, double s1, double z0, double z1) {
    if (s1 - s0 < 1e-6) return;
    if (along_x) addBox(w, {s0, c - t, z0}, {s1, c + t, z1}, material);
    else addBox(w, {c - t, s0, z0}, {c + t, s1, z1}, material);
  };
  if (std::isnan(door)) {
    seg(a, b, 0, g.height_m);
    return;
  }
  const double d0 = door - g.door_width_m / 2, d1 = door + g.door_width_m / 2;
  seg(a, d0, 0, g.height_m);
  seg(d1, b, 0, g.height_m);
  seg(d0, d1, g.door_height_m, g.height_m);  // lintel
}

}  // namespace

WorldSpec generateWorld(const GeneratorConfig& g, uint64_t seed) {
  if (g.rooms_x < 1 || g.rooms_y < 1 || g.room_min_m < 2 * g.door_width_m || g.room_max_m < g.room_min_m)
    throw WorldError("generator: need rooms_x, rooms_y >= 1 and door_width_m*2 <= room_min_m <= room_max_m");
  Rng rng(seed * 0x9E3779B97F4A7C15ull + 1);
  WorldSpec w;
  w.name = "random_" + std::to_string(seed);
  w.resolution_m = g.resolution_m;

  detail::addMaterials(w, rng);

  // Room grid: column widths and row depths.
  std::vector<double> xs{0.0}, ys{0.0};
  for (int i = 0; i < g.rooms_x; ++i) xs.push_back(xs.back() + rng.uniform(g.room_min_m, g.room_max_m));
  for (int j = 0; j < g.rooms_y; ++j) ys.push_back(ys.back() + rng.uniform(g.room_min_m, g.room_max_m));
  const double t = g.wall_thickness_m;
  const double H = g.height_m;
  w.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-t, -t, -t), Eigen::Vector3d(xs.back() + t, ys.back() + t, H + t));

  addBox(w, {-t, -t, -t}, {xs.back() + t, ys.back() + t, 0}, "floor");
  addBox(w, {-t, -t, H}, {xs.back() + t, ys.back() + t, H + t}, "ceiling");

  // Outer walls.
  addWall(w, g, true, 0, -t, xs.back() + t, NAN, "wall");
  addWall(w, g, true, ys.back(), -t, xs.back() + t, NAN, "wall");
  addWall(w, g, false, 0, -t, ys.back() + t, NAN, "wall");
  addWall(w, g, false, xs.back(), -t, ys.back() + t, NAN, "wall");

  // Inner walls, each cell boundary with a door (a spanning tree is guaranteed by giving every
  // inner wall segment a door; some get an open arch instead).
  auto doorPos = [&](double a, double b) { return rng.uniform(a + g.door_width_m, b - g.door_width_m); };
  std::vector<std::pair<double, double>> doors;  // door centres, kept free of furniture
  for (int i = 1; i < g.rooms_x; ++i)
    for (int j = 0; j < g.rooms_y; ++j) {
      const double d = doorPos(ys[j], ys[j + 1]);
      addWall(w, g, false, xs[i], ys[j], ys[j + 1], d, "wall");
      doors.emplace_back(xs[i], d);
    }
  for (int j = 1; j < g.rooms_y; ++j)
    for (int i = 0; i < g.rooms_x; ++i) {
      const double d = doorPos(xs[i], xs[i + 1]);
      addWall(w, g, true, ys[j], xs[i], xs[i + 1], d, "wall");
      doors.emplace_back(d, ys[j]);
    }

  // Furniture per room, kept off the doors and off the room centre (where the start is).
  for (int i = 0; i < g.rooms_x; ++i)
    for (int j = 0; j < g.rooms_y; ++j) {
      const Room r{xs[i] + t, ys[j] + t, xs[i + 1] - t, ys[j + 1] - t};
      const Eigen::Vector2d centre((r.x0 + r.x1) / 2, (r.y0 + r.y1) / 2);
      // The heading is left to the simulator (the most open direction: a random one often faced a
      // wall within 1.4 m); the draw stays so that every seed still gives the world it gave before.
      (void)rng.uniform(-M_PI, M_PI);
      w.starts.push_back({Eigen::Vector3d(centre.x(), centre.y(), 1.4), std::numeric_limits<double>::quiet_NaN()});
      for (int n = 0; n < g.furniture_per_room; ++n) {
        for (int attempt = 0; attempt < 20; ++attempt) {
          const int kind = rng.integer(0, 5);
          const double sx = kind == 4 ? 0.3 : rng.uniform(0.4, 2.0), sy = kind == 4 ? 0.3 : rng.uniform(0.4, 1.0);
          const double x = rng.uniform(r.x0 + sx / 2, r.x1 - sx / 2), y = rng.uniform(r.y0 + sy / 2, r.y1 - sy / 2);
          bool blocked = (Eigen::Vector2d(x, y) - centre).norm() < 1.2 + std::max(sx, sy) / 2;
          for (const auto& [dx, dy] : doors)
            blocked |= std::abs(x - dx) < sx / 2 + 1.0 && std::abs(y - dy) < sy / 2 + 1.0;
          if (blocked) continue;
          const Eigen::Vector3d lo(x - sx / 2, y - sy / 2, 0), hi(x + sx / 2, y + sy / 2, 0);
          switch (kind) {
            case 0:  // sofa: seat and back
              addBox(w, lo, {hi.x(), hi.y(), 0.45}, "fabric");
              addBox(w, lo, {hi.x(), lo.y() + 0.2, 0.9}, "fabric");
              break;
            case 1:  // table: top and a central leg
              addBox(w, {lo.x(), lo.y(), 0.7}, {hi.x(), hi.y(), 0.78}, "wood");
              addBox(w, {x - 0.1, y - 0.1, 0}, {x + 0.1, y + 0.1, 0.7}, "wood");
              break;
            case 2:  // shelf: tall and thin
              addBox(w, lo, {hi.x(), lo.y() + 0.4, rng.uniform(1.6, 2.4)}, "wood");
              break;
            case 3:  // chair
              addBox(w, {x - 0.25, y - 0.25, 0}, {x + 0.25, y + 0.25, 0.45}, "wood");
              addBox(w, {x - 0.25, y - 0.25, 0}, {x + 0.25, y - 0.15, 1.0}, "wood");
              break;
            case 4: {  // floor lamp: pole and shade, on a voxel centre so that the thin pole holds voxels
              const double px = (std::floor(x / g.resolution_m) + 0.5) * g.resolution_m;
              const double py = (std::floor(y / g.resolution_m) + 0.5) * g.resolution_m;
              addCylinder(w, px, py, 0.05, 0, 1.6, "metal");
              addCylinder(w, px, py, 0.25, 1.6, 1.9, "fabric");
              break;
            }
            default:  // pillar
              addCylinder(w, x, y, rng.uniform(0.15, 0.35), 0, H, "metal");
              break;
          }
          break;
        }
      }
    }
  validate(w, "generator");
  return w;
}
}  // namespace uav_dqn::sim
