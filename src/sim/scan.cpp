// OctoMap files (.bt, .ot) as worlds: loading (with the checks a corrupt file needs) and saving.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <octomap/OcTree.h>

#include "sim/world.h"
#include "sim/world_detail.h"

namespace uav_dqn::sim {

using detail::hash01;
using detail::scale;

namespace {

// The free leaves of a tree, as key cubes (the observed free space of a scan).
template <typename Tree>
std::vector<FreeLeaf> freeLeaves(const Tree& tree) {
  std::vector<FreeLeaf> out;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it)
    if (!tree.isNodeOccupied(*it)) out.push_back({it.getIndexKey(), 1 << (tree.getTreeDepth() - it.getDepth())});
  return out;
}

}  // namespace

World loadOctomapFile(const std::string& path, double margin_m, UnknownSpace unknown) {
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
  w.unknown_is_occupied = unknown == UnknownSpace::kOccupied;
  if (auto* color = dynamic_cast<octomap::ColorOcTree*>(abstract.get())) {
    abstract.release();
    w.tree.reset(color);
    if (w.unknown_is_occupied) w.known_free = freeLeaves(*color);
  } else if (auto* plain = dynamic_cast<octomap::OcTree*>(abstract.get())) {
    if (w.unknown_is_occupied) w.known_free = freeLeaves(*plain);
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

void saveOctree(const octomap::ColorOcTree& tree, const std::string& path) {
  const std::string tmp = path + ".tmp";
  // Our own stream, checked after the last byte: OctoMap's write(path) reports success even when
  // the disk is full and the file is cut short.
  bool written = false;
  {
    std::ofstream out(tmp, std::ios::binary);
    written = out && tree.write(out);
    out.flush();
    written = written && out.good();
    out.close();
    written = written && !out.fail();
  }
  if (!written) {
    std::remove(tmp.c_str());
    throw WorldError(path + ": cannot write OctoMap file (disk full or not writable)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw WorldError(path + ": cannot move the written OctoMap into place");
  }
}
}  // namespace uav_dqn::sim
