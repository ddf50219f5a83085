// Worlds of the simulator: a description (YAML or generated) of boxes and cylinders with
// materials, built into an octomap::ColorOcTree; or any OctoMap file loaded as it is.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <octomap/ColorOcTree.h>

namespace uav_dqn::sim {

// Every problem with a world (file missing, bad YAML, corrupt OctoMap, bad values) is a WorldError
// whose message names the file and what is wrong.
class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Rgb = std::array<uint8_t, 3>;

enum class Texture { kPlain, kChecker, kStripes, kBricks, kNoise };

struct Material {
  Rgb color{180, 180, 180};
  Rgb color2{110, 110, 110};  // second colour of a texture
  Texture texture = Texture::kPlain;
  double texture_scale_m = 0.4;  // period of the pattern
  double noise = 0.06;           // per-voxel brightness jitter, fraction
};

struct Solid {
  enum class Shape { kBox, kCylinder };
  Shape shape = Shape::kBox;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // box: corners; cylinder: z range in min/max.z()
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // cylinder axis (vertical)
  double radius = 0.0;                               // cylinder radius
  std::string material;
};

struct StartPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // metres, world frame
  double yaw_rad = 0.0;  // REP 103: counter-clockwise from +x; NaN ("yaw_deg: auto"): the simulator
                         // turns the start to the most open of 16 headings
  double reach_m = 0.0;  // how far a flight from here can get before the world ends (0: no end)
};

// A world as a description. Later solids paint over earlier ones.
struct WorldSpec {
  std::string name;
  double resolution_m = 0.1;
  Eigen::AlignedBox3d bounds;  // leaving it is a collision
  std::vector<StartPose> starts;
  std::vector<std::pair<std::string, Material>> materials;
  std::vector<Solid> solids;

  const Material& material(const std::string& name) const;  // throws WorldError
};

// A free leaf of a scan: the cube of span^3 voxels from key.
struct FreeLeaf {
  octomap::OcTreeKey key;
  int span = 1;
};

// What a scan's unknown space (neither occupied nor observed free) is: occupied (the default for
// scans: not a start, not free to fly, and the camera sees it as a surface) or free.
enum class UnknownSpace { kOccupied, kFree };

// A world ready to simulate: the OctoMap is the single source of geometry and colour.
struct World {
  std::string name;
  std::shared_ptr<const WorldSpec> spec;  // the description it was built from; null for scans
  bool unknown_is_occupied = false;       // a scan loaded with UnknownSpace::kOccupied
  std::vector<FreeLeaf> known_free;       // its observed free space (then everything else is solid)
  std::shared_ptr<octomap::ColorOcTree> tree;
  Eigen::AlignedBox3d bounds;
  std::vector<StartPose> starts;
};

// YAML <-> description. `source` names the input in error messages.
WorldSpec parseWorldYaml(const std::string& text, const std::string& source);
WorldSpec loadWorldYaml(const std::string& path);
std::string worldToYaml(const WorldSpec& spec);

// Throws WorldError naming the first thing that is wrong (unknown material, empty bounds, a start
// outside the bounds, a resolution out of range...).
void validate(const WorldSpec& spec, const std::string& source);

// Seeded generator of indoor worlds: a grid of rooms joined by doorways, some rooms turned into
// corridors, furnished with sofas, tables, chairs, shelves, lamps and pillars. The same seed gives
// the same world on every machine (own integer RNG, no std distributions).
struct GeneratorConfig {
  int rooms_x = 3;
  int rooms_y = 2;
  double room_min_m = 4.0;
  double room_max_m = 7.0;
  double height_m = 3.0;
  double wall_thickness_m = 0.2;
  double door_width_m = 1.2;
  double door_height_m = 2.2;
  int furniture_per_room = 5;
  double resolution_m = 0.1;
};
WorldSpec generateWorld(const GeneratorConfig& config, uint64_t seed);

// The families of generated worlds, as world arguments FAMILY:SEED (docs/simulator.md):
//   rooms     the grid of furnished rooms above (random:SEED is the same world)
//   corridor  a corridor of width 1.6-4 m and height 2.4-4 m along a self-avoiding walk (straight
//             runs, L and U turns, dead-end branches at T junctions) or a closed loop, with doorways,
//             narrowings, ducts, beams, lamps and boxes; its starts know their reach (the dead end)
//   hall      one hall of 12-30 x 10-24 m, 3-6 m high, with pillars, partitions and clutter
//   office    a corridor with furnished rooms off both sides through doors
//   mixed     one of the four, drawn by the seed
// kGeneratorVersion changes whenever a seed of any family would give another world: a benchmark
// suite names the version it was made with (config/benchmark/suite.yaml).
constexpr int kGeneratorVersion = 2;
const std::vector<std::string>& generatorFamilies();
WorldSpec generateFamily(const std::string& family, uint64_t seed);  // throws WorldError

// A voxel of material m at key k, centre p, has the colour materialTexture(m, p) scaled by
// materialJitter(m, k) (the per-voxel brightness noise); the renderer evaluates the texture at the
// hit point instead of the centre.
Rgb materialTexture(const Material& m, const Eigen::Vector3d& p);
double materialJitter(const Material& m, const octomap::OcTreeKey& k);
bool solidContains(const Solid& s, const Eigen::Vector3d& p);

// Voxelises the description: every voxel whose centre lies inside a solid is occupied and coloured
// by the solid's material (textures are evaluated at the voxel centre).
std::shared_ptr<octomap::ColorOcTree> buildOctree(const WorldSpec& spec);

// Loads a .bt or .ot file. A tree without colours gets a deterministic colouring by height and
// position that still shows geometry. Bounds are the tree's occupied extent plus margin_m; start
// poses are left empty (see findStartPoses).
World loadOctomapFile(const std::string& path, double margin_m = 0.5, UnknownSpace unknown = UnknownSpace::kOccupied);

// Resolves a world argument: an embedded name (a YAML file in worlds_dir), FAMILY:SEED of a
// generator family (random:SEED as rooms:SEED), a YAML path, or an OctoMap file (.bt / .ot).
World loadWorld(const std::string& world_arg, const std::string& worlds_dir,
                UnknownSpace unknown = UnknownSpace::kOccupied);
World buildWorld(const WorldSpec& spec);

// Saves the world's tree as .ot (for octovis), atomically: a temporary file, then rename.
void saveOctree(const octomap::ColorOcTree& tree, const std::string& path);

}  // namespace uav_dqn::sim
