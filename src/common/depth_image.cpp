#include "common/depth_image.h"

#include <cmath>
#include <cstdint>
#include <cstring>

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>

namespace uav_dqn {

std::string depthInMetres(const sensor_msgs::Image& image, std::vector<float>& metres) {
  namespace enc = sensor_msgs::image_encodings;
  const size_t w = image.width, h = image.height;
  const bool is_float = image.encoding == enc::TYPE_32FC1, is_mm = image.encoding == enc::TYPE_16UC1;
  if (!is_float && !is_mm)
    return "encoding '" + image.encoding + "' is not a depth encoding (32FC1 metres or 16UC1 millimetres, REP 118)";
  if (image.is_bigendian) return "big-endian depth images are not supported";
  const size_t pixel = is_float ? 4 : 2;
  // cv_bridge wraps the message's bytes as they are; a size it would read past is refused first.
  if (w == 0 || h == 0 || image.step < w * pixel || image.data.size() < image.step * h)
    return "a " + std::to_string(w) + "x" + std::to_string(h) + " " + image.encoding + " image holds " +
           std::to_string(image.data.size()) + " bytes at step " + std::to_string(image.step);
  cv_bridge::CvImageConstPtr view;
  try {
    view = cv_bridge::toCvShare(image, nullptr);  // the message's data as a cv::Mat, no copy
  } catch (const cv_bridge::Exception& e) {
    return std::string("cv_bridge: ") + e.what();
  }
  metres.resize(w * h);
  for (size_t v = 0; v < h; ++v) {
    if (is_float) {
      std::memcpy(&metres[v * w], view->image.ptr<float>(static_cast<int>(v)), w * sizeof(float));
      continue;
    }
    const uint16_t* mm = view->image.ptr<uint16_t>(static_cast<int>(v));
    for (size_t u = 0; u < w; ++u) metres[v * w + u] = mm[u] == 0 ? NAN : static_cast<float>(mm[u]) * 1e-3f;
  }
  return "";
}

}  // namespace uav_dqn
