// The world description: its YAML schema (parse, validate, write) and the world argument
// (embedded name, random:SEED, YAML or OctoMap file). Voxeliser: voxelize.cpp; OctoMap files:
// scan.cpp; generated worlds: generator.cpp.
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

#include "sim/world_detail.h"

namespace uav_dqn::sim {
namespace {

using detail::scale;
using detail::solidBox;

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
  for (size_t i = 0; i < spec.solids.size(); ++i) {
    const Solid& s = spec.solids[i];
    spec.material(s.material);  // throws on unknown
    const Eigen::AlignedBox3d box = solidBox(s);
    if (!box.min().allFinite() || !box.max().allFinite() || !std::isfinite(s.radius))
      throw WorldError(source + ": solid " + std::to_string(i) + " has a coordinate that is not finite");
    // A solid beyond the bounds could never be reached (and, past the OctoMap's key range, it would
    // not be representable): refuse it rather than build it silently.
    const Eigen::Vector3d slack = Eigen::Vector3d::Constant(spec.resolution_m);
    if ((box.min().array() < (spec.bounds.min() - slack).array()).any() ||
        (box.max().array() > (spec.bounds.max() + slack).array()).any())
      throw WorldError(source + ": solid " + std::to_string(i) + " reaches outside the bounds");
  }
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

World loadWorld(const std::string& world_arg, const std::string& worlds_dir, UnknownSpace unknown) {
  namespace fs = std::filesystem;
  const std::string ext = fs::path(world_arg).extension().string();
  if (ext == ".bt" || ext == ".ot") return loadOctomapFile(world_arg, 0.5, unknown);
  if (ext == ".yaml" || ext == ".yml") return buildWorld(loadWorldYaml(world_arg));
  const size_t colon = world_arg.find(':');
  if (colon != std::string::npos && world_arg.find('/') == std::string::npos) {
    const std::string family = world_arg.substr(0, colon), seed = world_arg.substr(colon + 1);
    char* end = nullptr;
    errno = 0;
    const unsigned long long value = std::strtoull(seed.c_str(), &end, 10);
    if (seed.empty() || !std::isdigit(static_cast<unsigned char>(seed[0])) || *end != '\0' || errno == ERANGE)
      throw WorldError("world '" + world_arg + "': expected " + family + ":<seed>, a non-negative integer below 2^64");
    return buildWorld(generateFamily(family, value));
  }
  const fs::path embedded = fs::path(worlds_dir) / (world_arg + ".yaml");
  if (world_arg.find('/') == std::string::npos && fs::exists(embedded)) return buildWorld(loadWorldYaml(embedded));
  std::string names;
  if (fs::is_directory(worlds_dir))
    for (const auto& e : fs::directory_iterator(worlds_dir))
      if (e.path().extension() == ".yaml") names += " " + e.path().stem().string();
  throw WorldError("world '" + world_arg + "': not an embedded world (" + (names.empty() ? " none found" : names) +
                   " ), not FAMILY:<seed> (rooms, corridor, hall, office, mixed; random = rooms), and not a .yaml/.bt/.ot file");
}
}  // namespace uav_dqn::sim
