#include "evfuse/vision/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

#include <opencv2/imgproc.hpp>

namespace evfuse::vision {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kShift = 4;  // sub-pixel bits of the series drawing
constexpr double kSubpixel = 1 << kShift;
constexpr int kLineWidth = 2;

const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);
const cv::Scalar kLegendBorder(160, 160, 160);

// BGR, after the "tab10" qualitative palette without its grey; purple, brown and pink made more
// saturated and a royal blue added, so that no colour is within 40 per channel of a grey level
// (anti-aliased text) or of another colour blended with the white background or grid (line edges).
const std::array<cv::Scalar, kPlotPaletteSize> kPalette = {
    cv::Scalar(180, 119, 31),  // blue
    cv::Scalar(14, 127, 255),  // orange
    cv::Scalar(44, 160, 44),   // green
    cv::Scalar(40, 39, 214),   // red
    cv::Scalar(200, 80, 150),  // purple
    cv::Scalar(30, 75, 150),   // brown
    cv::Scalar(180, 40, 230),  // pink
    cv::Scalar(34, 189, 188),  // olive
    cv::Scalar(207, 190, 23),  // cyan
    cv::Scalar(230, 20, 0),    // royal blue
};

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Height of a text line including the part below the baseline.
int line_height(const std::string& text, double font, int thickness) {
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(text, kFont, font, thickness, &baseline);
  return sz.height + baseline;
}

int text_width(const std::string& text, double font, int thickness) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, font, thickness, &baseline).width;
}

// Sizes of everything, derived from the image size.
struct Style {
  double tick_font = 0;
  double label_font = 0;
  double title_font = 0;
  int title_thickness = 1;
  int pad = 0;
  int tick_len = 0;
  int marker_radius = 0;
  int swatch = 0;
};

Style style_for(const PlotParams& p) {
  const double s = std::clamp(std::min(p.width, p.height) / 600.0, 0.7, 4.0);
  Style st;
  st.tick_font = 0.45 * s;
  st.label_font = 0.55 * s;
  st.title_font = 0.7 * s;
  st.title_thickness = s >= 1.0 ? 2 : 1;
  st.pad = static_cast<int>(std::lround(6 * s));
  st.tick_len = static_cast<int>(std::lround(5 * s));
  st.marker_radius = std::max(2, static_cast<int>(std::lround(3 * s)));
  st.swatch = static_cast<int>(std::lround(24 * s));
  // A long title shrinks to fit the width (down to 40 % of its normal size).
  if (!p.title.empty()) {
    const int room = p.width - 2 * st.pad;
    const int w = text_width(p.title, st.title_font, st.title_thickness);
    if (w > room) {
      st.title_font = std::max(0.4 * st.title_font, st.title_font * room / w);
      if (st.title_font < 0.7) st.title_thickness = 1;
    }
  }
  return st;
}

double tick_value(double lo, double hi, int i, int n) {
  return i == n ? hi : lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(n);
}

// Inclusive pixel edges of the plot area.
struct Layout {
  int left = 0;
  int top = 0;
  int right = 0;
  int bottom = 0;
};

Layout layout_for(const PlotParams& p, const Style& st) {
  const int tick_h = line_height("0", st.tick_font, 1);
  int y_tick_w = 0;
  for (int i = 0; i <= p.y_ticks; ++i) {
    y_tick_w = std::max(
        y_tick_w,
        text_width(format_tick_label(tick_value(p.y_min, p.y_max, i, p.y_ticks)), st.tick_font, 1));
  }
  const int label_h = line_height("Ag", st.label_font, 1);
  int left = st.pad + y_tick_w + st.pad + st.tick_len;
  if (!p.y_label.empty()) left += label_h + st.pad;
  int bottom = st.tick_len + st.pad + tick_h + st.pad;
  if (!p.x_label.empty()) bottom += label_h + st.pad;
  int top = std::max(2 * st.pad, tick_h / 2 + st.pad);
  if (!p.title.empty()) {
    top = std::max(top, st.pad + line_height(p.title, st.title_font, st.title_thickness) + st.pad);
  }
  const int last_x_w = text_width(format_tick_label(p.x_max), st.tick_font, 1);
  int right = std::max(3 * st.pad, last_x_w / 2 + st.pad);

  // Long labels must not squeeze the plot area away.
  left = std::min(left, p.width * 2 / 5);
  right = std::min(right, p.width / 5);
  top = std::min(top, p.height * 3 / 10);
  bottom = std::min(bottom, p.height * 3 / 10);

  Layout l;
  l.left = left;
  l.top = top;
  l.right = p.width - 1 - right;
  l.bottom = p.height - 1 - bottom;
  return l;
}

Layout layout_for(const PlotParams& p) { return layout_for(p, style_for(p)); }

enum class HAlign { kLeft, kCenter, kRight };

// Draws `text` with its top edge at `top` (the baseline lies below it).
void put_text(cv::Mat& img, const std::string& text, int x, int top, HAlign align, double font,
              int thickness, const cv::Scalar& color) {
  if (text.empty()) return;
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(text, kFont, font, thickness, &baseline);
  int x0 = x;
  if (align == HAlign::kCenter) x0 = x - sz.width / 2;
  if (align == HAlign::kRight) x0 = x - sz.width;
  cv::putText(img, text, cv::Point(x0, top + sz.height), kFont, font, color, thickness,
              cv::LINE_AA);
}

// Draws `text` rotated by 90 degrees counter-clockwise, centred on (cx, cy), darkening only.
void put_text_vertical(cv::Mat& img, const std::string& text, int cx, int cy, double font,
                       const cv::Scalar& color) {
  if (text.empty()) return;
  int baseline = 0;
  const cv::Size sz = cv::getTextSize(text, kFont, font, 1, &baseline);
  cv::Mat horizontal(sz.height + baseline + 2, sz.width + 2, CV_8UC3, kWhite);
  cv::putText(horizontal, text, cv::Point(1, 1 + sz.height), kFont, font, color, 1, cv::LINE_AA);
  cv::Mat vertical;
  cv::rotate(horizontal, vertical, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect target(cx - vertical.cols / 2, cy - vertical.rows / 2, vertical.cols,
                        vertical.rows);
  const cv::Rect visible = target & cv::Rect(0, 0, img.cols, img.rows);
  if (visible.empty()) return;
  const cv::Rect source(visible.x - target.x, visible.y - target.y, visible.width, visible.height);
  cv::Mat dst = img(visible);
  cv::min(dst, vertical(source), dst);
}

// A point in plot-area (ROI) pixel coordinates, in extended precision so that mapping and
// clipping of huge data values cannot overflow.
struct LPoint {
  long double x = 0;
  long double y = 0;
};

LPoint to_area(const PlotParams& p, const Layout& l, double x, double y) {
  const long double w = l.right - l.left;
  const long double h = l.bottom - l.top;
  const long double u =
      (static_cast<long double>(x) - p.x_min) / (static_cast<long double>(p.x_max) - p.x_min);
  const long double v =
      (static_cast<long double>(y) - p.y_min) / (static_cast<long double>(p.y_max) - p.y_min);
  return {u * w, h - v * h};
}

bool finite(const cv::Point2d& pt) { return std::isfinite(pt.x) && std::isfinite(pt.y); }

// Beyond this many pixels from the plot area, long double (64-bit mantissa) no longer places a
// slanted line's crossing of the area to a small fraction of a pixel.
constexpr long double kPreciseRange = 1e12L;

// Liang-Barsky clipping of segment a-b to [lo, hi] on both axes; false when nothing is left.
// Each cut end is put exactly on its boundary and its other coordinate is interpolated from the
// endpoint nearer to that boundary, so axis-parallel segments between huge coordinates stay
// exact. A slanted segment whose both ends lie beyond kPreciseRange is dropped: where it crosses
// the area is lost to rounding. The results are finite and inside the rectangle.
bool clip_segment(LPoint& a, LPoint& b, long double lo_x, long double hi_x, long double lo_y,
                  long double hi_y) {
  const long double dx = b.x - a.x;
  const long double dy = b.y - a.y;
  long double t0 = 0;
  long double t1 = 1;
  std::size_t k0 = 4;  // boundary that cuts the start; 4 = none
  std::size_t k1 = 4;  // boundary that cuts the end
  const std::array<long double, 4> pv = {-dx, dx, -dy, dy};
  const std::array<long double, 4> qv = {a.x - lo_x, hi_x - a.x, a.y - lo_y, hi_y - a.y};
  const std::array<long double, 4> bounds = {lo_x, hi_x, lo_y, hi_y};
  for (std::size_t i = 0; i < 4; ++i) {
    if (pv[i] == 0) {
      if (qv[i] < 0) return false;
      continue;
    }
    const long double t = qv[i] / pv[i];
    if (pv[i] < 0) {
      if (t > t0) {
        t0 = t;
        k0 = i;
      }
    } else if (t < t1) {
      t1 = t;
      k1 = i;
    }
    if (t0 > t1) return false;
  }
  const LPoint a0 = a;
  const LPoint b0 = b;
  bool precise = true;
  const auto cut = [&](std::size_t k) -> LPoint {
    const long double bound = bounds[k];
    const bool vertical_bound = k < 2;  // x = bound
    const auto along = [vertical_bound](const LPoint& q) { return vertical_bound ? q.x : q.y; };
    const LPoint& from = std::fabs(bound - along(a0)) <= std::fabs(bound - along(b0)) ? a0 : b0;
    if (dx != 0 && dy != 0 && std::max(std::fabs(from.x), std::fabs(from.y)) > kPreciseRange) {
      precise = false;
    }
    if (vertical_bound) return {bound, from.y + (bound - from.x) * (dy / dx)};
    return {from.x + (bound - from.y) * (dx / dy), bound};
  };
  if (k0 < 4) a = cut(k0);
  if (k1 < 4) b = cut(k1);
  if (!precise) return false;
  for (LPoint* q : {&a, &b}) {
    if (!std::isfinite(q->x) || !std::isfinite(q->y)) return false;
    q->x = std::clamp(q->x, lo_x, hi_x);
    q->y = std::clamp(q->y, lo_y, hi_y);
  }
  return true;
}

cv::Point fixed(const LPoint& p) {
  return {static_cast<int>(std::lround(static_cast<double>(p.x) * kSubpixel)),
          static_cast<int>(std::lround(static_cast<double>(p.y) * kSubpixel))};
}

// Draws one series into `area` (the plot-area ROI; OpenCV clips to it).
void draw_series(cv::Mat& area, const PlotParams& p, const Layout& l, const Style& st,
                 const PlotSeries& s, const cv::Scalar& color) {
  // Clip in extended precision to a slightly larger rectangle first (keeps the fixed-point
  // coordinates small); the ROI then trims line caps and markers exactly at the area's edge.
  const long double margin = st.marker_radius + 2 * kLineWidth + 2;
  const long double lo_x = -margin;
  const long double lo_y = -margin;
  const long double hi_x = (l.right - l.left) + margin;
  const long double hi_y = (l.bottom - l.top) + margin;
  const auto segment = [&](double x0, double y0, double x1, double y1) {
    LPoint a = to_area(p, l, x0, y0);
    LPoint b = to_area(p, l, x1, y1);
    if (!clip_segment(a, b, lo_x, hi_x, lo_y, hi_y)) return;
    cv::line(area, fixed(a), fixed(b), color, kLineWidth, cv::LINE_AA, kShift);
  };
  const std::vector<cv::Point2d>& pts = s.points;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const cv::Point2d& a = pts[i - 1];
    const cv::Point2d& b = pts[i];
    if (!finite(a) || !finite(b)) continue;
    if (s.step) {
      segment(a.x, a.y, b.x, a.y);
      segment(b.x, a.y, b.x, b.y);
    } else {
      segment(a.x, a.y, b.x, b.y);
    }
  }
  if (!s.markers) return;
  for (const cv::Point2d& pt : pts) {
    if (!finite(pt)) continue;
    const LPoint c = to_area(p, l, pt.x, pt.y);
    if (c.x < lo_x || c.x > hi_x || c.y < lo_y || c.y > hi_y) continue;
    cv::circle(area, fixed(c), st.marker_radius << kShift, color, cv::FILLED, cv::LINE_AA, kShift);
  }
}

void draw_legend(cv::Mat& area, const Style& st, const std::vector<PlotSeries>& series) {
  if (series.empty()) return;
  const int text_h = line_height("Ag", st.tick_font, 1);
  const int row_h = text_h + st.pad;
  int text_w = 0;
  for (const PlotSeries& s : series)
    text_w = std::max(text_w, text_width(s.label, st.tick_font, 1));
  const int box_w = st.pad + st.swatch + st.pad + text_w + st.pad;
  const int box_h = static_cast<int>(series.size()) * row_h + st.pad;
  const int x0 = 2 * st.pad;
  const int y0 = area.rows - 1 - 2 * st.pad - box_h;
  const cv::Rect box(x0, y0, box_w, box_h);
  cv::rectangle(area, box, kWhite, cv::FILLED);
  cv::rectangle(area, box, kLegendBorder, 1);
  for (std::size_t i = 0; i < series.size(); ++i) {
    const int row_top = y0 + st.pad + static_cast<int>(i) * row_h;
    const int cy = row_top + text_h / 2;
    const cv::Scalar color = series_color(i);
    const int sx = x0 + st.pad;
    cv::line(area, cv::Point(sx, cy), cv::Point(sx + st.swatch, cy), color, kLineWidth,
             cv::LINE_AA);
    if (series[i].markers) {
      cv::circle(area, cv::Point(sx + st.swatch / 2, cy), st.marker_radius, color, cv::FILLED,
                 cv::LINE_AA);
    }
    put_text(area, series[i].label, sx + st.swatch + st.pad, row_top, HAlign::kLeft, st.tick_font,
             1, kBlack);
  }
}

}  // namespace

Status PlotParams::validate() const {
  const std::array<std::pair<const char*, double>, 4> bounds = {
      {{"x_min", x_min}, {"x_max", x_max}, {"y_min", y_min}, {"y_max", y_max}}};
  for (const auto& [name, v] : bounds) {
    if (!std::isfinite(v)) {
      return Error{std::string("PlotParams: ") + name + " must be a finite number, got " + num(v)};
    }
  }
  if (!(x_max > x_min)) {
    return Error{"PlotParams: x_max must be > x_min, got x_min=" + num(x_min) +
                 " x_max=" + num(x_max)};
  }
  if (!(y_max > y_min)) {
    return Error{"PlotParams: y_max must be > y_min, got y_min=" + num(y_min) +
                 " y_max=" + num(y_max)};
  }
  // The mapping divides by the span; it must itself be finite and non-zero.
  if (!std::isfinite(x_max - x_min)) {
    return Error{"PlotParams: x_max - x_min must be finite, got x_min=" + num(x_min) +
                 " x_max=" + num(x_max)};
  }
  if (!std::isfinite(y_max - y_min)) {
    return Error{"PlotParams: y_max - y_min must be finite, got y_min=" + num(y_min) +
                 " y_max=" + num(y_max)};
  }
  const std::array<std::pair<const char*, int>, 2> sizes = {{{"width", width}, {"height", height}}};
  for (const auto& [name, v] : sizes) {
    if (v < kPlotMinSize || v > kPlotMaxSize) {
      return Error{std::string("PlotParams: ") + name + " must be " + std::to_string(kPlotMinSize) +
                   ".." + std::to_string(kPlotMaxSize) + " px, got " + std::to_string(v)};
    }
  }
  const std::array<std::pair<const char*, int>, 2> ticks = {
      {{"x_ticks", x_ticks}, {"y_ticks", y_ticks}}};
  for (const auto& [name, v] : ticks) {
    if (v < 1 || v > kPlotMaxTicks) {
      return Error{std::string("PlotParams: ") + name + " must be 1.." +
                   std::to_string(kPlotMaxTicks) + " intervals, got " + std::to_string(v)};
    }
  }
  return {};
}

cv::Scalar series_color(std::size_t index) { return kPalette[index % kPalette.size()]; }

std::string format_tick_label(double value) {
  if (!std::isfinite(value)) return num(value);
  char buf[400];
  std::snprintf(buf, sizeof(buf), "%.2f", value);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

cv::Rect plot_area(const PlotParams& params) {
  const Layout l = layout_for(params);
  return {l.left, l.top, l.right - l.left + 1, l.bottom - l.top + 1};
}

cv::Point2d to_pixel(const PlotParams& params, double x, double y) {
  const Layout l = layout_for(params);
  const double w = l.right - l.left;
  const double h = l.bottom - l.top;
  return {l.left + (x - params.x_min) / (params.x_max - params.x_min) * w,
          l.bottom - (y - params.y_min) / (params.y_max - params.y_min) * h};
}

cv::Mat line_plot(const PlotParams& params, const std::vector<PlotSeries>& series) {
  if (!params.validate().ok()) return {};
  const Style st = style_for(params);
  const Layout l = layout_for(params, st);
  cv::Mat img(params.height, params.width, CV_8UC3, kWhite);
  const double w = l.right - l.left;
  const double h = l.bottom - l.top;

  // Grid and ticks.
  const int tick_h = line_height("0", st.tick_font, 1);
  for (int i = 0; i <= params.x_ticks; ++i) {
    const int x = l.left + static_cast<int>(std::lround(w * i / params.x_ticks));
    if (i > 0) cv::line(img, cv::Point(x, l.top), cv::Point(x, l.bottom - 1), kGrid, 1);
    cv::line(img, cv::Point(x, l.bottom), cv::Point(x, l.bottom + st.tick_len), kBlack, 1);
    put_text(img, format_tick_label(tick_value(params.x_min, params.x_max, i, params.x_ticks)), x,
             l.bottom + st.tick_len + st.pad, HAlign::kCenter, st.tick_font, 1, kBlack);
  }
  for (int i = 0; i <= params.y_ticks; ++i) {
    const int y = l.bottom - static_cast<int>(std::lround(h * i / params.y_ticks));
    if (i > 0) cv::line(img, cv::Point(l.left + 1, y), cv::Point(l.right, y), kGrid, 1);
    cv::line(img, cv::Point(l.left - st.tick_len, y), cv::Point(l.left, y), kBlack, 1);
    put_text(img, format_tick_label(tick_value(params.y_min, params.y_max, i, params.y_ticks)),
             l.left - st.tick_len - st.pad, y - tick_h / 2, HAlign::kRight, st.tick_font, 1,
             kBlack);
  }
  cv::line(img, cv::Point(l.left, l.top), cv::Point(l.left, l.bottom), kBlack, 1);
  cv::line(img, cv::Point(l.left, l.bottom), cv::Point(l.right, l.bottom), kBlack, 1);

  // Labels and title.
  put_text(img, params.x_label, (l.left + l.right) / 2,
           l.bottom + st.tick_len + st.pad + tick_h + st.pad, HAlign::kCenter, st.label_font, 1,
           kBlack);
  if (!params.y_label.empty()) {
    const int label_h = line_height(params.y_label, st.label_font, 1);
    put_text_vertical(img, params.y_label, st.pad + label_h / 2, (l.top + l.bottom) / 2,
                      st.label_font, kBlack);
  }
  put_text(img, params.title, params.width / 2, st.pad, HAlign::kCenter, st.title_font,
           st.title_thickness, kBlack);

  // Series and legend, clipped to the plot area.
  cv::Mat area = img(cv::Rect(l.left, l.top, l.right - l.left + 1, l.bottom - l.top + 1));
  for (std::size_t i = 0; i < series.size(); ++i) {
    draw_series(area, params, l, st, series[i], series_color(i));
  }
  draw_legend(area, st, series);
  return img;
}

}  // namespace evfuse::vision
