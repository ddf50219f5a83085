#include "sim/appearance.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "sim/world_detail.h"

namespace uav_dqn::sim {
namespace {


void checkRange(const std::pair<double, double>& r, double lo, double hi, const char* name) {
  if (!(std::isfinite(r.first) && std::isfinite(r.second) && r.first <= r.second && r.first >= lo && r.second <= hi))
    throw std::invalid_argument(std::string("appearance randomisation: ") + name + " must be [lo, hi] with " +
                                std::to_string(lo) + " <= lo <= hi <= " + std::to_string(hi));
}

void checkValue(double v, double lo, double hi, const char* name) {
  if (!(std::isfinite(v) && v >= lo && v <= hi))
    throw std::invalid_argument(std::string("appearance: ") + name + " must be in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "], got " + std::to_string(v));
}

}  // namespace

std::array<float, 6> Appearance::faceLight() const {
  const double az = light_azimuth_deg * M_PI / 180.0, el = light_elevation_deg * M_PI / 180.0;
  const double key[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  const double fill[3] = {-key[0], -key[1], key[2]};  // mirrored about the vertical
  std::array<float, 6> out{};
  for (int axis = 0; axis < 3; ++axis)
    for (int positive = 0; positive < 2; ++positive) {
      const double s = positive ? 1.0 : -1.0;
      out[axis * 2 + positive] = static_cast<float>(
          ambient + light_intensity * (std::max(0.0, s * key[axis]) + kFillRatio * std::max(0.0, s * fill[axis])));
    }
  return out;
}

void Appearance::validate() const {
  checkValue(light_azimuth_deg, -360.0, 720.0, "light_azimuth_deg");
  checkValue(light_elevation_deg, -90.0, 90.0, "light_elevation_deg");
  checkValue(light_intensity, 0.0, 4.0, "light_intensity");
  checkValue(ambient, 0.0, 4.0, "ambient");
  checkValue(exposure, 0.01, 16.0, "exposure");
  checkValue(gamma, 0.1, 10.0, "gamma");
  checkValue(noise_std, 0.0, 1.0, "noise_std");
  checkValue(blur_sigma_px, 0.0, 20.0, "blur_sigma_px");
  for (const auto& g : material_gain)
    for (float c : g) checkValue(c, 0.0, 16.0, "material_gain");
  for (float c : tint) checkValue(c, 0.0, 16.0, "tint");
}

void AppearanceRanges::validate() const {
  checkRange(material_gain, 0.0, 16.0, "material_gain");
  checkRange(light_azimuth_deg, -360.0, 720.0, "light_azimuth_deg");
  checkRange(light_elevation_deg, -90.0, 90.0, "light_elevation_deg");
  checkRange(light_intensity, 0.0, 4.0, "light_intensity");
  checkRange(ambient, 0.0, 4.0, "ambient");
  checkRange(exposure, 0.01, 16.0, "exposure");
  checkRange(gamma, 0.1, 10.0, "gamma");
  checkRange(noise_std, 0.0, 1.0, "noise_std");
  checkRange(blur_sigma_px, 0.0, 20.0, "blur_sigma_px");
}

Appearance drawAppearance(const Appearance& fixed, const AppearanceRanges& ranges, uint64_t seed, uint64_t draw,
                          size_t materials) {
  if (!ranges.enabled) return fixed;
  std::mt19937_64 gen(detail::splitmix64(detail::splitmix64(seed ^ 0xA99EA2A11CEull) + draw));
  auto pick = [&gen](const std::pair<double, double>& r) {
    return r.first + (r.second - r.first) * std::uniform_real_distribution<double>(0.0, 1.0)(gen);
  };
  Appearance a = fixed;
  a.light_azimuth_deg = pick(ranges.light_azimuth_deg);
  a.light_elevation_deg = pick(ranges.light_elevation_deg);
  a.light_intensity = pick(ranges.light_intensity);
  a.ambient = pick(ranges.ambient);
  a.exposure = pick(ranges.exposure);
  a.gamma = pick(ranges.gamma);
  a.noise_std = pick(ranges.noise_std);
  a.blur_sigma_px = pick(ranges.blur_sigma_px);
  a.material_gain.assign(materials, {1.0f, 1.0f, 1.0f});
  for (auto& g : a.material_gain)
    for (float& c : g) c = static_cast<float>(pick(ranges.material_gain));
  for (float& c : a.tint) c = static_cast<float>(pick(ranges.material_gain));
  return a;
}

AppearanceRanges loadAppearanceRanges(const std::string& yaml_path) {
  const YAML::Node r = YAML::LoadFile(yaml_path)["randomization"];
  AppearanceRanges ranges;
  ranges.enabled = r["enabled"].as<bool>();
  auto read = [&](const char* key, std::pair<double, double>& out) {
    if (r[key]) out = {r[key][0].as<double>(), r[key][1].as<double>()};
  };
  read("material_gain", ranges.material_gain);
  read("light_azimuth_deg", ranges.light_azimuth_deg);
  read("light_elevation_deg", ranges.light_elevation_deg);
  read("light_intensity", ranges.light_intensity);
  read("ambient", ranges.ambient);
  read("exposure", ranges.exposure);
  read("gamma", ranges.gamma);
  read("noise_std", ranges.noise_std);
  read("blur_sigma_px", ranges.blur_sigma_px);
  ranges.validate();
  return ranges;
}

void blurRgb(uint8_t* rgb, int width, int height, double sigma_px) {
  if (!(sigma_px > 0.05) || width < 1 || height < 1) return;
  const int radius = std::max(1, static_cast<int>(std::ceil(2.5 * sigma_px)));
  std::vector<float> kernel(2 * radius + 1);
  float sum = 0;
  for (int i = -radius; i <= radius; ++i) sum += kernel[i + radius] = std::exp(-0.5f * i * i / (sigma_px * sigma_px));
  for (float& k : kernel) k /= sum;
  // Separable, edges clamped: a horizontal pass into tmp, then a vertical one back into rgb. Each
  // pass adds the taps in turn over whole rows (contiguous, so the compiler vectorises them); every
  // output still sums its taps from left to right (top to bottom), as a per-pixel loop would.
  const size_t row = static_cast<size_t>(width) * 3;
  std::vector<float> tmp(row * height), padded(row + 6 * radius), sum_row(row);
  float* const pad = padded.data() + 3 * radius;  // pad[3 * x + c] for x in [-radius, width + radius)
  for (int y = 0; y < height; ++y) {
    const uint8_t* src = rgb + y * row;
    for (size_t j = 0; j < row; ++j) pad[j] = src[j];
    for (int x = 1; x <= radius; ++x)
      for (int c = 0; c < 3; ++c) pad[-3 * x + c] = src[c], pad[row + 3 * (x - 1) + c] = src[row - 3 + c];
    float* out = tmp.data() + y * row;
    std::fill(out, out + row, 0.0f);
    for (int i = 0; i <= 2 * radius; ++i) {
      const float k = kernel[i];
      const float* in = pad + 3 * (i - radius);
      for (size_t j = 0; j < row; ++j) out[j] += k * in[j];
    }
  }
  for (int y = 0; y < height; ++y) {
    std::fill(sum_row.begin(), sum_row.end(), 0.0f);
    for (int i = 0; i <= 2 * radius; ++i) {
      const float k = kernel[i];
      const float* in = tmp.data() + std::clamp(y + i - radius, 0, height - 1) * row;
      for (size_t j = 0; j < row; ++j) sum_row[j] += k * in[j];
    }
    uint8_t* dst = rgb + y * row;
    for (size_t j = 0; j < row; ++j) dst[j] = static_cast<uint8_t>(std::clamp(sum_row[j] + 0.5f, 0.0f, 255.0f));
  }
}

void addNoise(uint8_t* rgb, size_t bytes, double std_fraction, uint64_t noise_seed) {
  if (!(std_fraction > 0.0)) return;
  // Sum of four uniforms (a close, cheap approximation of a Gaussian), from a xorshift stream.
  uint64_t s = detail::splitmix64(noise_seed) | 1;
  const float scale = static_cast<float>(std_fraction * 255.0 * std::sqrt(3.0) / 65536.0);
  for (size_t i = 0; i < bytes; ++i) {
    s ^= s << 13, s ^= s >> 7, s ^= s << 17;
    const int sum = static_cast<int>(s & 0xFFFF) + static_cast<int>((s >> 16) & 0xFFFF) +
                    static_cast<int>((s >> 32) & 0xFFFF) + static_cast<int>((s >> 48) & 0xFFFF) - 2 * 65536;
    rgb[i] = static_cast<uint8_t>(std::clamp(rgb[i] + sum * scale + 0.5f, 0.0f, 255.0f));
  }
}

}  // namespace uav_dqn::sim
