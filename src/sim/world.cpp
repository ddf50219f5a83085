#include "sim/world.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

namespace uav_dqn::sim {
namespace {

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Uniform in [0, 1) from a hash of three integers.
double hash01(int64_t a, int64_t b, int64_t c, uint64_t salt = 0) {
  uint64_t h = splitmix64(static_cast<uint64_t>(a) ^ splitmix64(static_cast<uint64_t>(b) ^
                                                                splitmix64(static_cast<uint64_t>(c) ^ salt)));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// Deterministic RNG for the generator: same sequence on every platform.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next() { return splitmix64(state_++); }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0));
  }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(next() % static_cast<uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

 private:
  uint64_t state_;
};

const char* textureName(Texture t) {
  switch (t) {
    case Texture::kPlain: return "plain";
    case Texture::kChecker: return "checker";
    case Texture::kStripes: return "stripes";
    case Texture::kBricks: return "bricks";
    case Texture::kNoise: return "noise";
  }
  return "plain";
}

Texture parseTexture(const std::string& s, const std::string& where) {
  for (Texture t : {Texture::kPlain, Texture::kChecker, Texture::kStripes, Texture::kBricks, Texture::kNoise})
    if (s == textureName(t)) return t;
  throw WorldError(where + ": unknown texture '" + s + "' (expected plain, checker, stripes, bricks or noise)");
}

std::string at(const std::string& source, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return source;
  return source + ":" + std::to_string(m.line + 1);
}

template <int N>
Eigen::Matrix<double, N, 1> readVec(const YAML::Node& node, const std::string& key, const std::string& source) {
  const YAML::Node v = node[key];
  if (!v) throw WorldError(at(source, node) + ": missing '" + key + "'");
  if (!v.IsSequence() || v.size() != N)
    throw WorldError(at(source, v) + ": '" + key + "' must be a list of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    try {
      out[i] = v[i].as<double>();
    } catch (const YAML::Exception&) {
      throw WorldError(at(source, v[i]) + ": '" + key + "' element " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(out[i])) throw WorldError(at(source, v[i]) + ": '" + key + "' is not finite");
  }
  return out;
}

double readDouble(const YAML::Node& node, const std::string& key, const std::string& source, double fallback,
                  bool required = false) {
  const YAML::Node v = node[key];
  if (!v) {
    if (required) throw WorldError(at(source, node) + ": missing '" + key + "'");
    return fallback;
  }
  double d;
  try {
    d = v.as<double>();
  } catch (const YAML::Exception&) {
    throw WorldError(at(source, v) + ": '" + key + "' is not a number");
  }
  if (!std::isfinite(d)) throw WorldError(at(source, v) + ": '" + key + "' is not finite");
  return d;
}

Rgb readRgb(const YAML::Node& node, const std::string& key, const std::string& source, Rgb fallback) {
  if (!node[key]) return fallback;
  const Eigen::Vector3d c = readVec<3>(node, key, source);
  Rgb out;
  for (int i = 0; i < 3; ++i) {
    if (c[i] < 0 || c[i] > 255) throw WorldError(at(source, node[key]) + ": '" + key + "' components must be 0..255");
    out[i] = static_cast<uint8_t>(std::lround(c[i]));
  }
  return out;
}

Rgb scale(const Rgb& c, double f) {
  Rgb out;
  for (int i = 0; i < 3; ++i) out[i] = static_cast<uint8_t>(std::clamp(c[i] * f, 0.0, 255.0));
  return out;
}

Rgb mix(const Rgb& a, const Rgb& b, double t) {
  Rgb out;
  for (int i = 0; i < 3; ++i) out[i] = static_cast<uint8_t>(std::clamp(a[i] * (1 - t) + b[i] * t, 0.0, 255.0));
  return out;
}

// The material's pattern at point p (no per-voxel jitter).
Rgb textureAt(const Material& m, const Eigen::Vector3d& p) {
  const double s = std::max(m.texture_scale_m, 1e-3);
  Rgb c = m.color;
  switch (m.texture) {
    case Texture::kPlain: break;
    case Texture::kChecker: {
      const int64_t parity = static_cast<int64_t>(std::floor(p.x() / s) + std::floor(p.y() / s) + std::floor(p.z() / s));
      if (parity & 1) c = m.color2;
      break;
    }
    case Texture::kStripes:
      if (static_cast<int64_t>(std::floor((p.x() + p.y()) / s)) & 1) c = m.color2;
      break;
    case Texture::kBricks: {
      const double row_h = s / 2;
      const int64_t row = static_cast<int64_t>(std::floor(p.z() / row_h));
      const double along = p.x() + p.y() + (row & 1 ? s / 2 : 0.0);
      const double fa = along / s - std::floor(along / s);
      const double fz = p.z() / row_h - std::floor(p.z() / row_h);
      if (fa < 0.18 || fz < 0.25) c = m.color2;  // mortar
      break;
    }
    case Texture::kNoise: {
      const double t = hash01(static_cast<int64_t>(std::floor(p.x() / s)), static_cast<int64_t>(std::floor(p.y() / s)),
                              static_cast<int64_t>(std::floor(p.z() / s)), 77);
      c = mix(m.color, m.color2, t);
      break;
    }
  }
  return c;
}

double jitterOf(const Material& m, const octomap::OcTreeKey& k) {
  return 1.0 + m.noise * (2.0 * hash01(k[0], k[1], k[2], 13) - 1.0);
}

bool insideSolid(const Solid& s, const Eigen::Vector3d& p) {
  if (p.z() < s.min.z() || p.z() > s.max.z()) return false;
  if (s.shape == Solid::Shape::kBox)
    return p.x() >= s.min.x() && p.x() <= s.max.x() && p.y() >= s.min.y() && p.y() <= s.max.y();
  return (p.head<2>() - s.center).squaredNorm() <= s.radius * s.radius;
}

Eigen::AlignedBox3d solidBox(const Solid& s) {
  if (s.shape == Solid::Shape::kBox) return {s.min, s.max};
  return {Eigen::Vector3d(s.center.x() - s.radius, s.center.y() - s.radius, s.min.z()),
          Eigen::Vector3d(s.center.x() + s.radius, s.center.y() + s.radius, s.max.z())};
}

YAML::Node vecNode(const double* v, int n) {
  YAML::Node node(YAML::NodeType::Sequence);
  for (int i = 0; i < n; ++i) node.push_back(std::round(v[i] * 1e6) / 1e6);
  node.SetStyle(YAML::EmitterStyle::Flow);
  return node;
}

YAML::Node rgbNode(const Rgb& c) {
  YAML::Node node(YAML::NodeType::Sequence);
  for (uint8_t v : c) node.push_back(static_cast<int>(v));
  node.SetStyle(YAML::EmitterStyle::Flow);
  return node;
}

}  // namespace

const Material& WorldSpec::material(const std::string& name) const {
  for (const auto& [n, m] : materials)
    if (n == name) return m;
  throw WorldError("world '" + this->name + "': unknown material '" + name + "'");
}

WorldSpec parseWorldYaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw WorldError(source + ": line " + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw WorldError(source + ": a world file must be a YAML map with bounds, starts and solids");
  WorldSpec spec;
  try {
    spec.name = root["name"] ? root["name"].as<std::string>()
                             : std::filesystem::path(source).stem().string();
    spec.resolution_m = readDouble(root, "resolution_m", source, 0.1);
    const YAML::Node b = root["bounds"];
    if (!b) throw WorldError(source + ": missing 'bounds' (min and max corners in metres)");
    spec.bounds = Eigen::AlignedBox3d(readVec<3>(b, "min", source), readVec<3>(b, "max", source));

    const YAML::Node mats = root["materials"];
    if (mats) {
      if (!mats.IsMap()) throw WorldError(at(source, mats) + ": 'materials' must be a map of name -> material");
      for (const auto& kv : mats) {
        const std::string name = kv.first.as<std::string>();
        const YAML::Node m = kv.second;
        Material mat;
        mat.color = readRgb(m, "color", source, mat.color);
        mat.color2 = readRgb(m, "color2", source, scale(mat.color, 0.6));
        if (m["texture"]) mat.texture = parseTexture(m["texture"].as<std::string>(), at(source, m["texture"]));
        mat.texture_scale_m = readDouble(m, "texture_scale_m", source, mat.texture_scale_m);
        mat.noise = readDouble(m, "noise", source, mat.noise);
        if (mat.texture_scale_m <= 0) throw WorldError(at(source, m) + ": texture_scale_m must be > 0");
        if (mat.noise < 0 || mat.noise > 1) throw WorldError(at(source, m) + ": noise must be in [0, 1]");
        spec.materials.emplace_back(name, mat);
      }
    }

    const YAML::Node starts = root["starts"];
    if (starts) {
      if (!starts.IsSequence()) throw WorldError(at(source, starts) + ": 'starts' must be a list");
      for (const auto& s : starts) {
        StartPose p;
        p.position = readVec<3>(s, "position", source);
        if (s["yaw_deg"] && s["yaw_deg"].IsScalar() && s["yaw_deg"].Scalar() == "auto")
          p.yaw_rad = std::numeric_limits<double>::quiet_NaN();
        else
          p.yaw_rad = readDouble(s, "yaw_deg", source, 0.0) * M_PI / 180.0;
        p.reach_m = readDouble(s, "reach_m", source, 0.0);
        if (!(p.reach_m >= 0.0)) throw WorldError(at(source, s) + ": reach_m must be >= 0 (0: the world has no end)");
        spec.starts.push_back(p);
      }
    }

    const YAML::Node solids = root["solids"];
    if (!solids || !solids.IsSequence()) throw WorldError(source + ": missing 'solids' (a list of boxes and cylinders)");
    for (const auto& s : solids) {
      Solid solid;
      if (!s["material"]) throw WorldError(at(source, s) + ": solid without 'material'");
      solid.material = s["material"].as<std::string>();
      if (const YAML::Node box = s["box"]) {
        solid.shape = Solid::Shape::kBox;
        if (box["center"]) {
          const Eigen::Vector3d c = readVec<3>(box, "center", source), size = readVec<3>(box, "size", source);
          solid.min = c - size / 2;
          solid.max = c + size / 2;
        } else {
          solid.min = readVec<3>(box, "min", source);
          solid.max = readVec<3>(box, "max", source);
        }
        if ((solid.max.array() <= solid.min.array()).any())
          throw WorldError(at(source, box) + ": box max must be greater than min on every axis");
      } else if (const YAML::Node cyl = s["cylinder"]) {
        solid.shape = Solid::Shape::kCylinder;
        solid.center = readVec<2>(cyl, "center", source);
        solid.radius = readDouble(cyl, "radius", source, 0.0, true);
        const Eigen::Vector2d z = readVec<2>(cyl, "z", source);
        solid.min = Eigen::Vector3d(0, 0, z[0]);
        solid.max = Eigen::Vector3d(0, 0, z[1]);
        if (solid.radius <= 0 || z[1] <= z[0])
          throw WorldError(at(source, cyl) + ": cylinder needs radius > 0 and z: [low, high] with high > low");
      } else {
        throw WorldError(at(source, s) + ": solid must be a 'box' or a 'cylinder'");
      }
      spec.solids.push_back(solid);
    }
  } catch (const YAML::Exception& e) {
    throw WorldError(source + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  validate(spec, source);
  return spec;
}

void validate(const WorldSpec& spec, const std::string& source) {
  if (!(spec.resolution_m >= 0.01 && spec.resolution_m <= 1.0))
    throw WorldError(source + ": resolution_m must be in [0.01, 1.0], got " + std::to_string(spec.resolution_m));
  if (spec.bounds.isEmpty() || (spec.bounds.sizes().array() <= 0).any())
    throw WorldError(source + ": bounds max must be greater than min on every axis");
  const double extent = 65536 * spec.resolution_m / 2;  // OctoMap's addressable half-width
  if ((spec.bounds.min().array().abs() >= extent).any() || (spec.bounds.max().array().abs() >= extent).any())
    throw WorldError(source + ": bounds exceed the OctoMap's extent of +-" + std::to_string(extent) + " m");
  if (spec.solids.empty()) throw WorldError(source + ": no solids");
  for (const auto& s : spec.solids) spec.material(s.material);  // throws on unknown
  for (size_t i = 0; i < spec.starts.size(); ++i)
    if (!spec.bounds.contains(spec.starts[i].position))
      throw WorldError(source + ": start " + std::to_string(i) + " lies outside the bounds");
}

WorldSpec loadWorldYaml(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw WorldError(path + ": cannot open world file (missing or unreadable)");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseWorldYaml(ss.str(), path);
}

std::string worldToYaml(const WorldSpec& spec) {
  YAML::Node root;
  root["name"] = spec.name;
  root["resolution_m"] = spec.resolution_m;
  root["bounds"]["min"] = vecNode(spec.bounds.min().data(), 3);
  root["bounds"]["max"] = vecNode(spec.bounds.max().data(), 3);
  for (const auto& s : spec.starts) {
    YAML::Node n;
    n["position"] = vecNode(s.position.data(), 3);
    if (std::isnan(s.yaw_rad)) n["yaw_deg"] = "auto";
    else n["yaw_deg"] = std::round(s.yaw_rad * 180.0 / M_PI * 1e4) / 1e4;
    if (s.reach_m > 0) n["reach_m"] = s.reach_m;
    n.SetStyle(YAML::EmitterStyle::Flow);
    root["starts"].push_back(n);
  }
  for (const auto& [name, m] : spec.materials) {
    YAML::Node n;
    n["color"] = rgbNode(m.color);
    n["color2"] = rgbNode(m.color2);
    n["texture"] = textureName(m.texture);
    n["texture_scale_m"] = m.texture_scale_m;
    n["noise"] = m.noise;
    n.SetStyle(YAML::EmitterStyle::Flow);
    root["materials"][name] = n;
  }
  for (const auto& s : spec.solids) {
    YAML::Node n;
    if (s.shape == Solid::Shape::kBox) {
      n["box"]["min"] = vecNode(s.min.data(), 3);
      n["box"]["max"] = vecNode(s.max.data(), 3);
    } else {
      const double z[2] = {s.min.z(), s.max.z()};
      n["cylinder"]["center"] = vecNode(s.center.data(), 2);
      n["cylinder"]["radius"] = s.radius;
      n["cylinder"]["z"] = vecNode(z, 2);
    }
    n["material"] = s.material;
    n.SetStyle(YAML::EmitterStyle::Flow);
    root["solids"].push_back(n);
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::shared_ptr<octomap::ColorOcTree> buildOctree(const WorldSpec& spec) {
  validate(spec, "world '" + spec.name + "'");
  auto tree = std::make_shared<octomap::ColorOcTree>(spec.resolution_m);
  const float occupied = tree->getClampingThresMaxLog();
  for (const auto& s : spec.solids) {
    const Material& mat = spec.material(s.material);
    const Eigen::AlignedBox3d box = solidBox(s);
    const octomap::OcTreeKey lo = tree->coordToKey(box.min().x(), box.min().y(), box.min().z());
    const octomap::OcTreeKey hi = tree->coordToKey(box.max().x(), box.max().y(), box.max().z());
    octomap::OcTreeKey k;
    for (k[0] = lo[0]; k[0] <= hi[0]; ++k[0])
      for (k[1] = lo[1]; k[1] <= hi[1]; ++k[1])
        for (k[2] = lo[2]; k[2] <= hi[2]; ++k[2]) {
          const octomap::point3d c = tree->keyToCoord(k);
          const Eigen::Vector3d p(c.x(), c.y(), c.z());
          if (!insideSolid(s, p)) continue;
          octomap::ColorOcTreeNode* node = tree->updateNode(k, occupied, true);
          node->setLogOdds(occupied);
          const Rgb rgb = scale(textureAt(mat, p), jitterOf(mat, k));
          node->setColor(rgb[0], rgb[1], rgb[2]);
        }
  }
  tree->updateInnerOccupancy();
  return tree;
}

Rgb materialTexture(const Material& m, const Eigen::Vector3d& p) { return textureAt(m, p); }

double materialJitter(const Material& m, const octomap::OcTreeKey& k) { return jitterOf(m, k); }

bool solidContains(const Solid& s, const Eigen::Vector3d& p) { return insideSolid(s, p); }

World buildWorld(const WorldSpec& spec) {
  World w;
  w.name = spec.name;
  w.spec = std::make_shared<const WorldSpec>(spec);
  w.tree = buildOctree(spec);
  w.bounds = spec.bounds;
  w.starts = spec.starts;
  return w;
}

World loadOctomapFile(const std::string& path, double margin_m) {
  namespace fs = std::filesystem;
  if (!fs::exists(path)) throw WorldError(path + ": OctoMap file does not exist");
  const std::string ext = fs::path(path).extension().string();
  std::unique_ptr<octomap::AbstractOcTree> abstract;
  if (ext == ".ot") {
    abstract.reset(octomap::AbstractOcTree::read(path));
    if (!abstract) throw WorldError(path + ": corrupt or unsupported .ot file (OctoMap could not read it)");
    // OctoMap stops quietly at the end of a truncated file: compare with the header's node count.
    std::ifstream in(path);
    std::string line;
    size_t declared = 0;
    while (std::getline(in, line) && line != "data")
      if (line.rfind("size ", 0) == 0) declared = std::strtoull(line.c_str() + 5, nullptr, 10);
    if (declared != abstract->size())
      throw WorldError(path + ": corrupt .ot file: the header declares " + std::to_string(declared) +
                       " nodes, the data holds " + std::to_string(abstract->size()));
  } else if (ext == ".bt") {
    auto t = std::make_unique<octomap::OcTree>(0.1);
    if (!t->readBinary(path) || t->size() == 0)
      throw WorldError(path + ": corrupt or empty .bt file (OctoMap could not read it)");
    abstract = std::move(t);
  } else {
    throw WorldError(path + ": unknown OctoMap extension '" + ext + "' (expected .bt or .ot)");
  }

  World w;
  w.name = fs::path(path).stem().string();
  if (auto* color = dynamic_cast<octomap::ColorOcTree*>(abstract.get())) {
    abstract.release();
    w.tree.reset(color);
  } else if (auto* plain = dynamic_cast<octomap::OcTree*>(abstract.get())) {
    // Copy the occupied leaves at full depth and colour them deterministically.
    auto tree = std::make_shared<octomap::ColorOcTree>(plain->getResolution());
    const float occupied = tree->getClampingThresMaxLog();
    double zmin, zmax, unused;
    plain->getMetricMin(unused, unused, zmin);
    plain->getMetricMax(unused, unused, zmax);
    size_t voxels = 0;
    for (auto it = plain->begin_leafs(); it != plain->end_leafs(); ++it) {
      if (!plain->isNodeOccupied(*it)) continue;
      const unsigned span = 1u << (plain->getTreeDepth() - it.getDepth());
      voxels += static_cast<size_t>(span) * span * span;
      if (voxels > 50'000'000)
        throw WorldError(path + ": more than 50 million occupied voxels; use a coarser map");
      const octomap::OcTreeKey base = it.getIndexKey();
      octomap::OcTreeKey k;
      for (unsigned dx = 0; dx < span; ++dx)
        for (unsigned dy = 0; dy < span; ++dy)
          for (unsigned dz = 0; dz < span; ++dz) {
            k[0] = base[0] + dx, k[1] = base[1] + dy, k[2] = base[2] + dz;
            const octomap::point3d c = tree->keyToCoord(k);
            octomap::ColorOcTreeNode* node = tree->updateNode(k, occupied, true);
            node->setLogOdds(occupied);
            // Height bands (hue by height) with a 1 m checker and per-voxel jitter.
            const double t = std::clamp((c.z() - zmin) / std::max(zmax - zmin, 1e-6), 0.0, 1.0);
            Rgb band{static_cast<uint8_t>(60 + 170 * t), static_cast<uint8_t>(200 - 120 * std::abs(t - 0.5) * 2),
                     static_cast<uint8_t>(230 - 170 * t)};
            const bool odd = (static_cast<int64_t>(std::floor(c.x())) + static_cast<int64_t>(std::floor(c.y())) +
                              static_cast<int64_t>(std::floor(c.z()))) & 1;
            band = scale(band, (odd ? 0.8 : 1.0) * (0.94 + 0.12 * hash01(k[0], k[1], k[2], 5)));
            node->setColor(band[0], band[1], band[2]);
          }
    }
    tree->updateInnerOccupancy();
    w.tree = tree;
  } else {
    throw WorldError(path + ": the .ot file holds a '" + abstract->getTreeType() +
                     "' tree; expected OcTree or ColorOcTree");
  }
  double x0, y0, z0, x1, y1, z1;
  w.tree->getMetricMin(x0, y0, z0);
  w.tree->getMetricMax(x1, y1, z1);
  if (w.tree->size() == 0 || !(x1 > x0)) throw WorldError(path + ": the OctoMap holds no occupied space");
  const Eigen::Vector3d m = Eigen::Vector3d::Constant(margin_m);
  w.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, z0) - m, Eigen::Vector3d(x1, y1, z1) + m);
  return w;
}

World loadWorld(const std::string& world_arg, const std::string& worlds_dir) {
  namespace fs = std::filesystem;
  if (world_arg.rfind("random:", 0) == 0) {
    const std::string seed = world_arg.substr(7);
    char* end = nullptr;
    errno = 0;
    const unsigned long long value = std::strtoull(seed.c_str(), &end, 10);
    if (seed.empty() || !std::isdigit(static_cast<unsigned char>(seed[0])) || *end != '\0' || errno == ERANGE)
      throw WorldError("world '" + world_arg + "': expected random:<seed>, a non-negative integer below 2^64");
    return buildWorld(generateWorld(GeneratorConfig{}, value));
  }
  const std::string ext = fs::path(world_arg).extension().string();
  if (ext == ".bt" || ext == ".ot") return loadOctomapFile(world_arg);
  if (ext == ".yaml" || ext == ".yml") return buildWorld(loadWorldYaml(world_arg));
  const fs::path embedded = fs::path(worlds_dir) / (world_arg + ".yaml");
  if (world_arg.find('/') == std::string::npos && fs::exists(embedded)) return buildWorld(loadWorldYaml(embedded));
  std::string names;
  if (fs::is_directory(worlds_dir))
    for (const auto& e : fs::directory_iterator(worlds_dir))
      if (e.path().extension() == ".yaml") names += " " + e.path().stem().string();
  throw WorldError("world '" + world_arg + "': not an embedded world (" + (names.empty() ? " none found" : names) +
                   " ), not random:<seed>, and not a .yaml/.bt/.ot file");
}

void saveOctree(const octomap::ColorOcTree& tree, const std::string& path) {
  const std::string tmp = path + ".tmp";
  if (!tree.write(tmp)) {
    std::remove(tmp.c_str());
    throw WorldError(path + ": cannot write OctoMap file");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw WorldError(path + ": cannot move the written OctoMap into place");
  }
}

// ---------------------------------------------------------------------------------------------
// Generator

namespace {

struct Room {
  double x0, y0, x1, y1;
};

void addBox(WorldSpec& w, Eigen::Vector3d lo, Eigen::Vector3d hi, const std::string& material) {
  Solid s;
  s.shape = Solid::Shape::kBox;
  s.min = lo.cwiseMin(hi);
  s.max = lo.cwiseMax(hi);
  s.material = material;
  w.solids.push_back(s);
}

void addCylinder(WorldSpec& w, double x, double y, double r, double z0, double z1, const std::string& material) {
  Solid s;
  s.shape = Solid::Shape::kCylinder;
  s.center = {x, y};
  s.radius = r;
  s.min = {0, 0, z0};
  s.max = {0, 0, z1};
  s.material = material;
  w.solids.push_back(s);
}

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

  // Materials: a palette picked by the seed.
  const Rgb palette[] = {{196, 180, 150}, {150, 170, 190}, {200, 150, 130}, {160, 190, 150},
                         {210, 200, 170}, {120, 140, 170}, {190, 160, 190}, {170, 170, 170}};
  auto pick = [&]() { return palette[rng.integer(0, 7)]; };
  w.materials.push_back({"wall", Material{pick(), {90, 90, 90}, Texture::kBricks, rng.uniform(0.4, 0.8), 0.05}});
  w.materials.push_back({"floor", Material{{150, 120, 90}, {100, 80, 60}, Texture::kChecker, 0.5, 0.05}});
  w.materials.push_back({"ceiling", Material{{235, 235, 230}, {200, 200, 200}, Texture::kPlain, 0.5, 0.03}});
  w.materials.push_back({"fabric", Material{pick(), {60, 60, 80}, Texture::kNoise, 0.2, 0.08}});
  w.materials.push_back({"wood", Material{{140, 95, 55}, {110, 70, 40}, Texture::kStripes, 0.15, 0.05}});
  w.materials.push_back({"metal", Material{{180, 185, 190}, {120, 125, 130}, Texture::kStripes, 0.3, 0.04}});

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
            case 4:  // floor lamp: pole and shade
              addCylinder(w, x, y, 0.05, 0, 1.6, "metal");
              addCylinder(w, x, y, 0.25, 1.6, 1.9, "fabric");
              break;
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
