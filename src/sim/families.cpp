// The families of generated worlds (world.h: generateFamily): corridors, halls, offices, and the
// rooms of generator.cpp, each drawn from its seed with the generators' own RNG, so that a world
// argument FAMILY:SEED means the same world on every machine for one kGeneratorVersion.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "sim/world.h"
#include "sim/world_detail.h"

namespace uav_dqn::sim {
namespace {

using detail::addBox;
using detail::addCylinder;
using detail::Rng;

constexpr double kWall = 0.2;  // wall thickness, m
const double kAuto = std::numeric_limits<double>::quiet_NaN();  // yaw: the most open heading

// Floor and ceiling over the bounds' footprint.
void addFloorAndCeiling(WorldSpec& w, double x1, double y1, double height) {
  addBox(w, {-kWall, -kWall, -kWall}, {x1 + kWall, y1 + kWall, 0}, "floor");
  addBox(w, {-kWall, -kWall, height}, {x1 + kWall, y1 + kWall, height + kWall}, "ceiling");
}

// The four outer walls of the rectangle [0, x1] x [0, y1].
void addOuterWalls(WorldSpec& w, double x1, double y1, double height) {
  addBox(w, {-kWall, -kWall, 0}, {x1 + kWall, 0, height}, "wall");
  addBox(w, {-kWall, y1, 0}, {x1 + kWall, y1 + kWall, height}, "wall");
  addBox(w, {-kWall, 0, 0}, {0, y1, height}, "wall");
  addBox(w, {x1, 0, 0}, {x1 + kWall, y1, height}, "wall");
}

// Something standing or hanging at (x, y) with footprint sx x sy: crates, tables, shelves, lamps,
// ducts: obstacles at several heights.
void addClutter(WorldSpec& w, Rng& rng, double x, double y, double sx, double sy, double height) {
  const Eigen::Vector3d lo(x - sx / 2, y - sy / 2, 0), hi(x + sx / 2, y + sy / 2, 0);
  switch (rng.integer(0, 4)) {
    case 0:  // crate or cabinet on the floor
      addBox(w, lo, {hi.x(), hi.y(), rng.uniform(0.4, 1.5)}, rng.chance(0.5) ? "wood" : "metal");
      break;
    case 1:  // table: a top and a central leg
      addBox(w, {lo.x(), lo.y(), 0.72}, {hi.x(), hi.y(), 0.8}, "wood");
      addBox(w, {x - 0.1, y - 0.1, 0}, {x + 0.1, y + 0.1, 0.72}, "wood");
      break;
    case 2:  // shelf: tall
      addBox(w, lo, {hi.x(), hi.y(), std::min(height - 0.2, rng.uniform(1.6, 2.4))}, "wood");
      break;
    case 3:  // hanging lamp
      addCylinder(w, x, y, std::min(0.3, std::min(sx, sy) / 2), height - rng.uniform(0.5, 1.0), height, "fabric");
      break;
    default:  // a duct or a beam under the ceiling
      addBox(w, {lo.x(), lo.y(), height - rng.uniform(0.3, 0.6)}, {hi.x(), hi.y(), height}, "metal");
      break;
  }
}

// ---- corridors: a self-avoiding walk on a grid of cells, each cell a square of the corridor's
// width with strips to the cells it joins; straight runs, L, T (dead-end branches) and U turns,
// or a closed loop; doorways, narrowings, ducts, lamps and boxes along it.

enum Side { kEast, kNorth, kWest, kSouth };
const int kDx[4] = {1, 0, -1, 0}, kDy[4] = {0, 1, 0, -1};

struct Cell {
  int x, y;
  bool operator<(const Cell& o) const { return x != o.x ? x < o.x : y < o.y; }
};

int sideTowards(const Cell& a, const Cell& b) {
  for (int s = 0; s < 4; ++s)
    if (a.x + kDx[s] == b.x && a.y + kDy[s] == b.y) return s;
  return -1;
}

WorldSpec corridorWorld(uint64_t seed) {
  Rng rng(seed * 0xD1B54A32D192ED03ull + 11);
  WorldSpec w;
  w.name = "corridor_" + std::to_string(seed);
  detail::addMaterials(w, rng);
  const double width = rng.uniform(1.6, 4.0), height = rng.uniform(2.4, 4.0);
  const double cell = width + 2 * kWall + rng.uniform(0.6, 5.0);
  const bool loop = rng.chance(0.2);

  std::vector<Cell> path;
  std::set<Cell> used;
  if (loop) {
    const int a = rng.integer(3, 7), b = rng.integer(2, 5);
    for (int i = 0; i < a; ++i) path.push_back({i, 0});
    for (int j = 1; j < b; ++j) path.push_back({a - 1, j});
    for (int i = a - 2; i >= 0; --i) path.push_back({i, b - 1});
    for (int j = b - 2; j >= 1; --j) path.push_back({0, j});
  } else {
    const int n = rng.integer(8, 22);
    path.push_back({0, 0});
    used.insert(path.back());
    int dir = kEast;
    for (int k = 1; k < n; ++k) {
      // Straight on (always for the first cells), or a quarter turn; never back.
      const int first = k < 3 || rng.chance(0.55) ? 0 : (rng.chance(0.5) ? 1 : 3);
      const int second = first == 0 ? (rng.chance(0.5) ? 1 : 3) : 0;
      const int third = 4 - first - second;  // {0, 1, 3} less the other two
      bool moved = false;
      for (int turn : {first, second, third}) {
        const int d = (dir + turn) % 4;
        const Cell next{path.back().x + kDx[d], path.back().y + kDy[d]};
        if (used.count(next)) continue;
        path.push_back(next);
        used.insert(next);
        dir = d;
        moved = true;
        break;
      }
      if (!moved) break;
    }
  }
  for (const Cell& c : path) used.insert(c);

  // Which sides of each cell open into a neighbour.
  std::map<Cell, std::array<bool, 4>> open;
  auto join = [&](const Cell& a, const Cell& b) {
    open[a][sideTowards(a, b)] = true;
    open[b][sideTowards(b, a)] = true;
  };
  for (const Cell& c : path) open[c] = {false, false, false, false};
  for (size_t i = 1; i < path.size(); ++i) join(path[i - 1], path[i]);
  if (loop) join(path.back(), path.front());

  // The starts: along the main path, heading along it; features keep away from them.
  std::vector<size_t> start_cells{0};
  if (path.size() >= 6) start_cells.push_back(path.size() / 3);
  if (path.size() >= 9) start_cells.push_back(2 * path.size() / 3);
  std::set<Cell> quiet;  // start cells and their neighbours on the path
  for (size_t i : start_cells)
    for (size_t k = i == 0 ? 0 : i - 1; k <= std::min(path.size() - 1, i + 1); ++k) quiet.insert(path[k]);

  // T junctions: short dead-end branches off the path.
  if (!loop)
    for (size_t i = 2; i + 1 < path.size(); ++i) {
      if (quiet.count(path[i]) || !rng.chance(0.15)) continue;
      const int side = rng.integer(0, 3);
      Cell at = path[i];
      const int length = rng.integer(1, 2);
      for (int k = 0; k < length; ++k) {
        const Cell next{at.x + kDx[side], at.y + kDy[side]};
        if (used.count(next)) break;
        used.insert(next);
        open[next] = {false, false, false, false};
        join(at, next);
        at = next;
      }
    }

  int min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  for (const Cell& c : used)
    min_x = std::min(min_x, c.x), min_y = std::min(min_y, c.y), max_x = std::max(max_x, c.x), max_y = std::max(max_y, c.y);
  const double x1 = (max_x - min_x + 1) * cell, y1 = (max_y - min_y + 1) * cell;
  w.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-kWall, -kWall, -kWall), Eigen::Vector3d(x1 + kWall, y1 + kWall, height + kWall));
  auto centre = [&](const Cell& c) {
    return Eigen::Vector2d((c.x - min_x + 0.5) * cell, (c.y - min_y + 0.5) * cell);
  };
  for (const Cell& c : used) {  // floor and ceiling under the corridor's cells only (fewer voxels)
    const Eigen::Vector2d m = centre(c);
    addBox(w, {m.x() - cell / 2, m.y() - cell / 2, -kWall}, {m.x() + cell / 2, m.y() + cell / 2, 0}, "floor");
    addBox(w, {m.x() - cell / 2, m.y() - cell / 2, height}, {m.x() + cell / 2, m.y() + cell / 2, height + kWall}, "ceiling");
  }

  const double half = width / 2;
  for (const auto& [c, sides] : open) {
    const Eigen::Vector2d m = centre(c);
    for (int s = 0; s < 4; ++s) {
      const Eigen::Vector2d along(kDx[s], kDy[s]), across(-kDy[s], kDx[s]);
      if (sides[s]) {  // a strip to the cell's edge, walled on both sides
        for (double sign : {-1.0, 1.0}) {
          const Eigen::Vector2d a = m + along * half + across * sign * half;
          const Eigen::Vector2d b = m + along * (cell / 2) + across * sign * (half + kWall);
          addBox(w, {a.x(), a.y(), 0}, {b.x(), b.y(), height}, "wall");
        }
      } else {  // the square's side is a wall, corners included
        const Eigen::Vector2d a = m + along * half + across * (half + kWall);
        const Eigen::Vector2d b = m + along * (half + kWall) - across * (half + kWall);
        addBox(w, {a.x(), a.y(), 0}, {b.x(), b.y(), height}, "wall");
      }
    }
  }

  // Features in the cells away from the starts: a doorway, a narrowing, ducts, lamps, boxes.
  const double passage = 1.1;  // the narrowest free width left, m
  for (const auto& [c, sides] : open) {
    if (quiet.count(c)) continue;
    const Eigen::Vector2d m = centre(c);
    const int open_sides = sides[0] + sides[1] + sides[2] + sides[3];
    for (int s = 0; s < 2; ++s) {
      if (open_sides != 2 || !sides[s] || !sides[s + 2]) continue;  // straight runs only
      const Eigen::Vector2d along(kDx[s], kDy[s]), across(-kDy[s], kDx[s]);
      auto box = [&](double a0, double a1, double c0, double c1, double z0, double z1, const char* mat) {
        // A sliver thinner than 1.5 voxels would hold no voxel centre (the voxeliser refuses it).
        if (std::abs(a1 - a0) < 0.15 || std::abs(c1 - c0) < 0.15 || std::abs(z1 - z0) < 0.15) return;
        const Eigen::Vector2d p = m + along * a0 + across * c0, q = m + along * a1 + across * c1;
        addBox(w, {p.x(), p.y(), z0}, {q.x(), q.y(), z1}, mat);
      };
      const double reach_along = cell / 2 - 0.3;
      if (rng.chance(0.25) && width > passage + 0.2) {  // a doorway across the corridor
        const double door = rng.uniform(passage, std::min(width - 0.1, 1.6));
        const double off = rng.uniform(-(width - door) / 2, (width - door) / 2);
        const double a = rng.uniform(-reach_along, reach_along - 0.2);
        box(a, a + 0.2, -half, off - door / 2, 0, height, "wall");
        box(a, a + 0.2, off + door / 2, half, 0, height, "wall");
        const double lintel = rng.uniform(2.0, 2.3);
        if (height > lintel + 0.15) box(a, a + 0.2, off - door / 2, off + door / 2, lintel, height, "wall");
      }
      if (rng.chance(0.2) && width > passage + 0.3) {  // a narrowing: a column or cabinet from one wall
        const double depth = rng.uniform(0.3, width - passage);
        const double a = rng.uniform(-reach_along, reach_along - 1.0), len = rng.uniform(0.4, 2.0);
        const double sign = rng.chance(0.5) ? 1.0 : -1.0;
        box(a, std::min(a + len, reach_along), sign * half, sign * (half - depth), 0,
            rng.chance(0.6) ? height : rng.uniform(0.8, 2.0), rng.chance(0.5) ? "wood" : "metal");
      }
      if (rng.chance(0.3)) {  // a duct along the ceiling on one side
        const double sign = rng.chance(0.5) ? 1.0 : -1.0, depth = rng.uniform(0.3, std::min(0.9, width - passage + 0.3));
        box(-cell / 2, cell / 2, sign * half, sign * (half - depth), height - rng.uniform(0.25, 0.5), height, "metal");
      }
      if (rng.chance(0.25) && height > 2.7) {  // a beam across
        const double a = rng.uniform(-reach_along, reach_along - 0.3);
        box(a, a + 0.3, -half, half, height - rng.uniform(0.25, 0.45), height, "metal");
      }
      if (rng.chance(0.3)) {  // a hanging lamp
        const double a = rng.uniform(-reach_along, reach_along), b = rng.uniform(-half + 0.3, half - 0.3);
        const Eigen::Vector2d p = m + along * a + across * b;
        addCylinder(w, p.x(), p.y(), rng.uniform(0.12, 0.25), height - rng.uniform(0.4, 0.8), height, "fabric");
      }
      if (rng.chance(0.3) && width > passage + 0.4) {  // a box or a bench against a wall
        const double depth = rng.uniform(0.4, std::min(1.0, width - passage));
        const double a = rng.uniform(-reach_along, reach_along - 1.2), sign = rng.chance(0.5) ? 1.0 : -1.0;
        box(a, a + rng.uniform(0.5, 1.2), sign * half, sign * (half - depth), 0, rng.uniform(0.4, 1.2), "wood");
      }
    }
  }

  // Starts: heading along the path; reach: the centreline to the dead end, less a margin per turn
  // (a flight cuts corners) and the body's clearance at the end.
  const double z = std::min(1.5, height / 2);
  for (size_t i : start_cells) {
    const Eigen::Vector2d m = centre(path[i]);
    const Cell& next = i + 1 < path.size() ? path[i + 1] : path.front();
    const int s = sideTowards(path[i], next);
    double reach = 0.0;
    if (!loop) {
      int turns = 0;
      for (size_t k = i + 1; k + 1 < path.size(); ++k)
        turns += sideTowards(path[k - 1], path[k]) != sideTowards(path[k], path[k + 1]);
      reach = std::max(1.0, (path.size() - 1 - i) * cell + half - 0.4 - 0.5 * turns);
    }
    w.starts.push_back({Eigen::Vector3d(m.x(), m.y(), z), std::atan2(kDy[s], kDx[s]), reach});
  }
  validate(w, "generator (corridor)");
  return w;
}

// ---- halls: one large room with pillars on a grid, free-standing partitions and clutter.

bool nearAny(const std::vector<Eigen::Vector2d>& points, double x, double y, double r) {
  for (const auto& p : points)
    if ((p - Eigen::Vector2d(x, y)).norm() < r) return true;
  return false;
}

WorldSpec hallWorld(uint64_t seed) {
  Rng rng(seed * 0xA24BAED4963EE407ull + 13);
  WorldSpec w;
  w.name = "hall_" + std::to_string(seed);
  detail::addMaterials(w, rng);
  const double x1 = rng.uniform(12.0, 30.0), y1 = rng.uniform(10.0, 24.0), height = rng.uniform(3.0, 6.0);
  w.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-kWall, -kWall, -kWall), Eigen::Vector3d(x1 + kWall, y1 + kWall, height + kWall));
  addFloorAndCeiling(w, x1, y1, height);
  addOuterWalls(w, x1, y1, height);

  std::vector<Eigen::Vector2d> starts;
  for (int i = 0; i < 4; ++i) starts.emplace_back(rng.uniform(2.0, x1 - 2.0), rng.uniform(2.0, y1 - 2.0));
  const double keep = 1.6;  // free radius around a start, m

  // Pillars on a grid, some left out.
  const double spacing = rng.uniform(3.5, 7.0), radius = rng.uniform(0.2, 0.45);
  const bool square = rng.chance(0.4);
  for (double x = rng.uniform(1.5, spacing); x < x1 - 1.0; x += spacing)
    for (double y = rng.uniform(1.5, spacing); y < y1 - 1.0; y += spacing) {
      if (rng.chance(0.2) || nearAny(starts, x, y, keep + radius)) continue;
      if (square) addBox(w, {x - radius, y - radius, 0}, {x + radius, y + radius, height}, "metal");
      else addCylinder(w, x, y, radius, 0, height, "metal");
    }
  // Partitions: free-standing walls, some lower than the ceiling.
  for (int n = rng.integer(0, 4); n > 0; --n) {
    const bool along_x = rng.chance(0.5);
    const double len = rng.uniform(2.0, 6.0), top = rng.chance(0.5) ? height : rng.uniform(1.5, height);
    const double x = rng.uniform(1.0, x1 - 1.0), y = rng.uniform(1.0, y1 - 1.0);
    const double hx = along_x ? len / 2 : 0.08, hy = along_x ? 0.08 : len / 2;
    bool blocked = false;
    for (const auto& s : starts)
      blocked |= std::abs(s.x() - x) < hx + keep && std::abs(s.y() - y) < hy + keep;
    if (blocked) continue;
    addBox(w, {std::max(0.0, x - hx), std::max(0.0, y - hy), 0}, {std::min(x1, x + hx), std::min(y1, y + hy), top}, "wall");
  }
  // Clutter at a density drawn per hall.
  const int clutter = static_cast<int>(rng.uniform(0.0, 0.05) * x1 * y1);
  for (int n = 0; n < clutter; ++n) {
    const double sx = rng.uniform(0.4, 1.6), sy = rng.uniform(0.4, 1.2);
    const double x = rng.uniform(sx / 2, x1 - sx / 2), y = rng.uniform(sy / 2, y1 - sy / 2);
    if (nearAny(starts, x, y, keep + std::max(sx, sy) / 2)) continue;
    addClutter(w, rng, x, y, sx, sy, height);
  }
  const double z = std::min(1.5, height / 2);
  for (const auto& s : starts) w.starts.push_back({Eigen::Vector3d(s.x(), s.y(), z), kAuto, 0.0});
  validate(w, "generator (hall)");
  return w;
}

// ---- offices: a straight corridor with rooms off both sides through doors, furnished.

WorldSpec officeWorld(uint64_t seed) {
  Rng rng(seed * 0x9FB21C651E98DF25ull + 17);
  WorldSpec w;
  w.name = "office_" + std::to_string(seed);
  detail::addMaterials(w, rng);
  const double length = rng.uniform(20.0, 45.0), cw = rng.uniform(1.8, 3.0), height = rng.uniform(2.6, 3.4);
  const double below = rng.uniform(3.5, 6.0), above = rng.uniform(3.5, 6.0);
  const double y0 = below, y1c = below + cw, y1 = below + cw + above;  // corridor: [y0, y1c]
  w.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-kWall, -kWall, -kWall), Eigen::Vector3d(length + kWall, y1 + kWall, height + kWall));
  addFloorAndCeiling(w, length, y1, height);
  addOuterWalls(w, length, y1, height);
  const double door_h = 2.1;

  // Rooms on each side: walls along the corridor with one door per room, walls between rooms.
  std::vector<Eigen::Vector2d> room_centres;
  for (int side = 0; side < 2; ++side) {
    const double wall_y = side == 0 ? y0 : y1c;  // the corridor's wall on this side
    const double far_y = side == 0 ? 0.0 : y1;
    std::vector<double> xs{0.0};
    while (xs.back() < length - 3.0) xs.push_back(std::min(length, xs.back() + rng.uniform(3.0, 6.0)));
    if (length - xs.back() < 3.0) xs.back() = length;
    for (size_t i = 0; i + 1 < xs.size(); ++i) {
      const double a = xs[i], b = xs[i + 1], door_w = rng.uniform(1.0, 1.4);
      const double door = rng.uniform(a + 0.3 + door_w / 2, b - 0.3 - door_w / 2);
      const double t0 = wall_y - kWall / 2, t1 = wall_y + kWall / 2;
      addBox(w, {a, t0, 0}, {door - door_w / 2, t1, height}, "wall");
      addBox(w, {door + door_w / 2, t0, 0}, {b, t1, height}, "wall");
      addBox(w, {door - door_w / 2, t0, door_h}, {door + door_w / 2, t1, height}, "wall");
      if (i > 0) addBox(w, {a - kWall / 2, std::min(far_y, wall_y), 0}, {a + kWall / 2, std::max(far_y, wall_y), height}, "wall");
      // Furniture, kept off the door and off the room's centre.
      const double ry0 = std::min(far_y, wall_y) + kWall, ry1 = std::max(far_y, wall_y) - kWall;
      const Eigen::Vector2d mid((a + b) / 2, (ry0 + ry1) / 2);
      room_centres.push_back(mid);
      for (int n = rng.integer(1, 5); n > 0; --n) {
        const double sx = rng.uniform(0.4, 1.6), sy = rng.uniform(0.4, 1.0);
        const double x = rng.uniform(a + kWall + sx / 2, b - kWall - sx / 2), y = rng.uniform(ry0 + sy / 2, ry1 - sy / 2);
        const bool blocked = (Eigen::Vector2d(x, y) - mid).norm() < 1.3 + std::max(sx, sy) / 2 ||
                             (std::abs(x - door) < sx / 2 + 1.0 && std::abs(y - wall_y) < sy / 2 + 1.0);
        if (!blocked) addClutter(w, rng, x, y, sx, sy, height);
      }
    }
  }
  // The corridor: lamps and ducts overhead, a bench or a cabinet now and then, away from its ends.
  for (double x = 4.0; x < length - 4.0; x += rng.uniform(2.0, 5.0)) {
    if (rng.chance(0.4))
      addCylinder(w, x, rng.uniform(y0 + 0.4, y1c - 0.4), rng.uniform(0.12, 0.25), height - rng.uniform(0.4, 0.7), height, "fabric");
    if (rng.chance(0.25)) {
      const double depth = rng.uniform(0.3, std::max(0.35, cw - 1.2));
      const bool low = rng.chance(0.5);
      addBox(w, {x, low ? y0 : y1c - depth, low ? 0.0 : height - 0.4}, {x + rng.uniform(0.6, 1.6), low ? y0 + depth : y1c, low ? rng.uniform(0.4, 1.1) : height}, "metal");
    }
  }
  const double z = std::min(1.5, height / 2), mid_y = (y0 + y1c) / 2;
  w.starts.push_back({Eigen::Vector3d(1.5, mid_y, z), 0.0, 0.0});
  w.starts.push_back({Eigen::Vector3d(length - 1.5, mid_y, z), M_PI, 0.0});
  for (size_t i = 0; i < room_centres.size() && w.starts.size() < 6; i += 2)
    w.starts.push_back({Eigen::Vector3d(room_centres[i].x(), room_centres[i].y(), z), kAuto, 0.0});
  validate(w, "generator (office)");
  return w;
}

}  // namespace

const std::vector<std::string>& generatorFamilies() {
  static const std::vector<std::string> families{"rooms", "corridor", "hall", "office", "mixed"};
  return families;
}

WorldSpec generateFamily(const std::string& family, uint64_t seed) {
  if (family == "rooms" || family == "random") return generateWorld(GeneratorConfig{}, seed);
  if (family == "corridor") return corridorWorld(seed);
  if (family == "hall") return hallWorld(seed);
  if (family == "office") return officeWorld(seed);
  if (family == "mixed") {  // one of the four, drawn by the seed
    static const char* kinds[] = {"rooms", "corridor", "hall", "office"};
    return generateFamily(kinds[detail::splitmix64(seed ^ 0x6d69786564ull) % 4], seed);
  }
  std::string names;
  for (const auto& f : generatorFamilies()) names += " " + f;
  throw WorldError("generator: unknown family '" + family + "' (families:" + names + ", and random = rooms)");
}

}  // namespace uav_dqn::sim
