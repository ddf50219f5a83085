#include "evaluation/plot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace uav_dqn::evaluation {

namespace {

const cv::Scalar kBlack(0, 0, 0), kGrid(225, 225, 225), kWhite(255, 255, 255), kBackdrop(190, 190, 190);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// About five round tick values covering [lo, hi].
std::vector<double> ticks(double lo, double hi) {
  const double raw = (hi - lo) / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  const double step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(std::abs(v) < 1e-12 * step ? 0 : v);
  return t;
}

std::string tickText(double v) {
  char buf[32];
  if (std::abs(v) >= 1e5 || (std::abs(v) < 1e-3 && v != 0)) std::snprintf(buf, sizeof buf, "%.1e", v);
  else std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

LinePlot::LinePlot(std::string title, std::string x_label, std::string y_label, int width, int height)
    : title_(std::move(title)), x_label_(std::move(x_label)), y_label_(std::move(y_label)), width_(width), height_(height) {}

void LinePlot::add(Series s, Layer layer) {
  if (s.x.size() != s.y.size()) throw std::invalid_argument("series '" + s.label + "': x and y differ in length");
  (layer == kBack ? back_ : front_).push_back(std::move(s));
}

void LinePlot::setBackdrop(Backdrop b) {
  if (!b.cells.empty() && b.cells.type() != CV_8UC1) throw std::invalid_argument("plot backdrop: cells must be CV_8U");
  if (!(b.cell > 0)) throw std::invalid_argument("plot backdrop: the cell size must be positive");
  backdrop_ = std::move(b);
}

cv::Point LinePlot::toPixel(double x, double y) const {
  const double u = area_.x + (x - x0_) / (x1_ - x0_) * area_.width;
  const double v = area_.y + area_.height - (y - y0_) / (y1_ - y0_) * area_.height;
  return {static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v))};
}

cv::Mat LinePlot::render() {
  std::vector<Series> series = back_;
  series.insert(series.end(), front_.begin(), front_.end());
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const Series& s : series)
    for (size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        xmin = std::min(xmin, s.x[i]), xmax = std::max(xmax, s.x[i]);
        ymin = std::min(ymin, s.y[i]), ymax = std::max(ymax, s.y[i]);
      }
  if (!std::isfinite(xmin)) throw std::invalid_argument("plot '" + title_ + "' has no finite point");
  const Backdrop& b = backdrop_;
  if (!b.cells.empty()) {
    xmin = std::min(xmin, b.x0), xmax = std::max(xmax, b.x0 + b.cells.cols * b.cell);
    ymin = std::min(ymin, b.y0), ymax = std::max(ymax, b.y0 + b.cells.rows * b.cell);
  }
  if (xmax - xmin < 1e-12) xmin -= 0.5, xmax += 0.5;
  if (ymax - ymin < 1e-12) ymin -= 0.5, ymax += 0.5;
  const double px = 0.02 * (xmax - xmin), py = 0.05 * (ymax - ymin);
  x0_ = xmin - px, x1_ = xmax + px, y0_ = ymin - py, y1_ = ymax + py;
  // The legend's rows go between the title and the plotting area; more than two rows make the
  // image taller rather than covering the plot (a flight_steps plot names 50 flights).
  const int left = 90, right = width_ - 30;  // the plotting area's columns
  std::vector<std::pair<const Series*, cv::Point>> legend;
  int lx = left, ly = 54, base = 0;
  for (const Series& s : series) {
    if (s.label.empty()) continue;
    const cv::Size sz = cv::getTextSize(s.label, kFont, 0.45, 1, &base);
    if (lx > left && lx + 28 + sz.width > right) lx = left, ly += 18;
    legend.push_back({&s, {lx, ly}});
    lx += 28 + sz.width + 24;
  }
  const int extra = std::max(0, ly - 54 - 18);
  area_ = cv::Rect(left, 96 + extra, right - left, height_ - 166);

  cv::Mat img(height_ + extra, width_, CV_8UC3, kWhite);
  for (double t : ticks(x0_, x1_)) {
    const int u = toPixel(t, y0_).x;
    cv::line(img, {u, area_.y}, {u, area_.br().y}, kGrid, 1);
    const std::string s = tickText(t);
    int base = 0;
    const cv::Size sz = cv::getTextSize(s, kFont, 0.45, 1, &base);
    cv::putText(img, s, {u - sz.width / 2, area_.br().y + 20}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
  }
  for (double t : ticks(y0_, y1_)) {
    const int v = toPixel(x0_, t).y;
    cv::line(img, {area_.x, v}, {area_.br().x, v}, kGrid, 1);
    const std::string s = tickText(t);
    int base = 0;
    const cv::Size sz = cv::getTextSize(s, kFont, 0.45, 1, &base);
    cv::putText(img, s, {area_.x - sz.width - 8, v + sz.height / 2}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
  }
  for (int r = 0; r < b.cells.rows; ++r)
    for (int c = 0; c < b.cells.cols; ++c)
      if (b.cells.at<uint8_t>(r, c))
        cv::rectangle(img, cv::Rect(toPixel(b.x0 + c * b.cell, b.y0 + (r + 1) * b.cell),
                                    toPixel(b.x0 + (c + 1) * b.cell, b.y0 + r * b.cell)),
                      kBackdrop, cv::FILLED);
  cv::rectangle(img, area_, kBlack, 1);
  for (const Series& s : series) {
    std::vector<cv::Point> run;
    auto flush = [&] {
      if (run.size() == 1) cv::circle(img, run[0], s.thickness, s.colour, cv::FILLED, cv::LINE_AA);
      if (run.size() > 1) cv::polylines(img, run, false, s.colour, s.thickness, cv::LINE_AA);
      run.clear();
    };
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) run.push_back(toPixel(s.x[i], s.y[i]));
      else flush();
    }
    flush();
  }
  const cv::Size title = cv::getTextSize(title_, kFont, 0.7, 2, &base);
  cv::putText(img, title_, {(width_ - title.width) / 2, 32}, kFont, 0.7, kBlack, 2, cv::LINE_AA);
  const cv::Size xl = cv::getTextSize(x_label_, kFont, 0.55, 1, &base);
  cv::putText(img, x_label_, {area_.x + (area_.width - xl.width) / 2, img.rows - 25}, kFont, 0.55, kBlack, 1, cv::LINE_AA);
  // The y label, written horizontally then turned a quarter to the left of the axis.
  const cv::Size yl = cv::getTextSize(y_label_, kFont, 0.55, 1, &base);
  cv::Mat label(yl.height + base + 4, yl.width + 4, CV_8UC3, kWhite);
  cv::putText(label, y_label_, {2, yl.height + 2}, kFont, 0.55, kBlack, 1, cv::LINE_AA);
  cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int top = std::max(0, area_.y + (area_.height - label.rows) / 2);
  if (label.rows <= img.rows - top && label.cols < area_.x - 50) label.copyTo(img(cv::Rect(8, top, label.cols, label.rows)));
  for (const auto& [s, at] : legend) {
    const cv::Size sz = cv::getTextSize(s->label, kFont, 0.45, 1, &base);
    cv::line(img, at, {at.x + 22, at.y}, s->colour, 3, cv::LINE_AA);
    cv::putText(img, s->label, {at.x + 28, at.y + sz.height / 2}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
  }
  return img;
}

std::vector<double> movingAverage(const std::vector<double>& v, size_t window) {
  window = std::max<size_t>(window, 1);
  std::vector<double> out(v.size());
  double sum = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    sum += v[i];
    if (i >= window) sum -= v[i - window];
    out[i] = sum / static_cast<double>(std::min(i + 1, window));
  }
  return out;
}

std::string pngBytes(const cv::Mat& image) {
  // zlib level 6 with its default strategy: half to a quarter of the bytes of OpenCV's default
  // (level 1, run-length strategy) for these plots, the same pixels, ~30 ms for a 960 x 774 one.
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, 6}))
    throw std::runtime_error("cannot encode the plot as a PNG");
  return std::string(bytes.begin(), bytes.end());
}

cv::Scalar paletteColour(size_t i) {
  // Okabe-Ito blue, vermillion, bluish green, orange, reddish purple, sky blue (BGR).
  static const cv::Scalar p[] = {{178, 114, 0}, {0, 94, 213}, {115, 158, 0}, {0, 159, 230}, {167, 121, 204}, {233, 180, 86}};
  return p[i % 6];
}

cv::Scalar lightColour(const cv::Scalar& c) {
  return {c[0] + (255 - c[0]) * 0.65, c[1] + (255 - c[1]) * 0.65, c[2] + (255 - c[2]) * 0.65};
}

}  // namespace uav_dqn::evaluation
