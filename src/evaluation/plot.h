// Line plots as PNG files (OpenCV drawing, no ROS): the paper's per-episode curves and memory over
// iterations, several series overlaid, with axes, ticks, labels and a legend.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace uav_dqn::evaluation {

struct Series {
  std::string label;  // legend text; empty: not in the legend (e.g. the raw curve under a smoothed one)
  std::vector<double> x, y;
  cv::Scalar colour;  // BGR
  int thickness = 2;
};

// A map under the series (a world's occupied cells seen from above, say): cell (row r, column c) of
// `cells` (CV_8U; non-zero cells are drawn in light grey) covers x in [x0 + c cell, x0 + (c + 1) cell)
// and y in [y0 + r cell, y0 + (r + 1) cell): row 0 at the lowest y.
struct Backdrop {
  cv::Mat cells;
  double x0 = 0, y0 = 0, cell = 1;
};

class LinePlot {
 public:
  LinePlot(std::string title, std::string x_label, std::string y_label, int width = 960, int height = 540);
  enum Layer { kBack, kFront };
  // Series are drawn back layer first, each layer in the order added. Throws
  // std::invalid_argument when x and y differ in length.
  void add(Series s, Layer layer = kFront);
  // Drawn under every series; its extent is part of the axis ranges. Throws std::invalid_argument
  // for cells that are not CV_8U or a cell size that is not positive.
  void setBackdrop(Backdrop b);

  // Draws every series. The axis ranges span all finite points and the backdrop (padded by 5 %);
  // non-finite points are skipped. The image is width x height, taller by what a legend of more
  // than two rows needs (the plotting area keeps its size). Throws std::invalid_argument when no
  // series has a finite point.
  cv::Mat render();
  // The pixel of data point (x, y) in the last render (column, row), and the plotting area.
  cv::Point toPixel(double x, double y) const;
  cv::Rect area() const { return area_; }

 private:
  std::string title_, x_label_, y_label_;
  int width_, height_;
  std::vector<Series> back_, front_;
  Backdrop backdrop_;
  cv::Rect area_;  // the plotting area inside the axes
  double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
};

// Trailing moving average over `window` values (fewer at the start).
std::vector<double> movingAverage(const std::vector<double>& v, size_t window);

// The image encoded as a PNG file's bytes; throws std::runtime_error.
std::string pngBytes(const cv::Mat& image);

// Colour of series i of a plot (a fixed, colour-blind-safe palette), and its light version.
cv::Scalar paletteColour(size_t i);
cv::Scalar lightColour(const cv::Scalar& c);

}  // namespace uav_dqn::evaluation
