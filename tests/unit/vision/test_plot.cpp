// The chart renderer: data-to-pixel mapping, series colours on and off the line, clipping to the
// plot area, step curves, markers, legend, title/axes, and PlotParams validation.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/vision/plot.hpp"

namespace {

namespace vis = evfuse::vision;

constexpr int kTolerance = 40;  // max per-channel difference for "this is the series colour"

bool is_color(const cv::Vec3b& px, const cv::Scalar& c) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(static_cast<int>(px[k]) - static_cast<int>(c[k])) > kTolerance) return false;
  }
  return true;
}

bool is_white(const cv::Vec3b& px) { return px[0] == 255 && px[1] == 255 && px[2] == 255; }

// Whether some pixel within `r` (Chebyshev) of `p` has colour `c`.
bool color_near(const cv::Mat& img, cv::Point2d p, const cv::Scalar& c, int r = 2) {
  const int cx = static_cast<int>(std::lround(p.x));
  const int cy = static_cast<int>(std::lround(p.y));
  for (int y = cy - r; y <= cy + r; ++y) {
    for (int x = cx - r; x <= cx + r; ++x) {
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      if (is_color(img.at<cv::Vec3b>(y, x), c)) return true;
    }
  }
  return false;
}

int count_color(const cv::Mat& img, const cv::Rect& r, const cv::Scalar& c) {
  int n = 0;
  const cv::Rect rr = r & cv::Rect(0, 0, img.cols, img.rows);
  for (int y = rr.y; y < rr.y + rr.height; ++y) {
    for (int x = rr.x; x < rr.x + rr.width; ++x) n += is_color(img.at<cv::Vec3b>(y, x), c) ? 1 : 0;
  }
  return n;
}

int count_non_white(const cv::Mat& img, const cv::Rect& r) {
  int n = 0;
  const cv::Rect rr = r & cv::Rect(0, 0, img.cols, img.rows);
  for (int y = rr.y; y < rr.y + rr.height; ++y) {
    for (int x = rr.x; x < rr.x + rr.width; ++x) n += is_white(img.at<cv::Vec3b>(y, x)) ? 0 : 1;
  }
  return n;
}

double distance_to_segment(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d ab = b - a;
  const double len2 = ab.dot(ab);
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const cv::Point2d q = a + t * ab;
  return std::hypot(p.x - q.x, p.y - q.y);
}

vis::PlotSeries series(std::vector<cv::Point2d> pts, bool step = false, bool markers = false) {
  vis::PlotSeries s;
  s.label = "series";
  s.points = std::move(pts);
  s.step = step;
  s.markers = markers;
  return s;
}

bool is_black(const cv::Vec3b& px) { return px[0] < 60 && px[1] < 60 && px[2] < 60; }

TEST(PlotMapping, DataCornersLandOnPlotAreaCorners) {
  vis::PlotParams p;
  p.title = "Title";
  p.x_label = "recall";
  p.y_label = "precision";
  p.x_min = -2;
  p.x_max = 3;
  p.y_min = 10;
  p.y_max = 50;
  p.width = 1000;
  p.height = 400;
  ASSERT_TRUE(p.validate().ok());
  const cv::Rect area = vis::plot_area(p);
  ASSERT_GT(area.width, p.width / 2);
  ASSERT_GT(area.height, p.height / 2);
  EXPECT_GT(area.x, 0);
  EXPECT_GT(area.y, 0);
  EXPECT_LT(area.x + area.width, p.width);
  EXPECT_LT(area.y + area.height, p.height);

  const cv::Point2d top_left = vis::to_pixel(p, p.x_min, p.y_max);
  const cv::Point2d bottom_right = vis::to_pixel(p, p.x_max, p.y_min);
  const cv::Point2d bottom_left = vis::to_pixel(p, p.x_min, p.y_min);
  const cv::Point2d top_right = vis::to_pixel(p, p.x_max, p.y_max);
  EXPECT_DOUBLE_EQ(top_left.x, area.x);
  EXPECT_DOUBLE_EQ(top_left.y, area.y);
  EXPECT_DOUBLE_EQ(bottom_right.x, area.x + area.width - 1);
  EXPECT_DOUBLE_EQ(bottom_right.y, area.y + area.height - 1);
  EXPECT_DOUBLE_EQ(bottom_left.x, area.x);
  EXPECT_DOUBLE_EQ(bottom_left.y, area.y + area.height - 1);
  EXPECT_DOUBLE_EQ(top_right.x, area.x + area.width - 1);
  EXPECT_DOUBLE_EQ(top_right.y, area.y);

  // The rendered axes run along the left and bottom edges of that area.
  const cv::Mat img = vis::line_plot(p, {});
  ASSERT_EQ(img.type(), CV_8UC3);
  ASSERT_EQ(img.cols, p.width);
  ASSERT_EQ(img.rows, p.height);
  const auto at = [&img](cv::Point2d q) {
    return img.at<cv::Vec3b>(static_cast<int>(q.y), static_cast<int>(q.x));
  };
  EXPECT_TRUE(is_black(at(bottom_left)));
  EXPECT_TRUE(is_black(at(top_left)));
  EXPECT_TRUE(is_black(at(bottom_right)));
  EXPECT_TRUE(is_black(at(vis::to_pixel(p, p.x_min, 30))));   // left axis
  EXPECT_TRUE(is_black(at(vis::to_pixel(p, 0.7, p.y_min))));  // bottom axis
  // Just outside the area, beside the axes, is no axis line.
  EXPECT_FALSE(is_black(at(vis::to_pixel(p, p.x_min, 33) - cv::Point2d(2, 0))));
  EXPECT_FALSE(is_black(at(vis::to_pixel(p, 0.7, p.y_min) + cv::Point2d(0, 2))));
}

TEST(PlotMapping, LinearAndYGrowsUpward) {
  vis::PlotParams p;
  p.x_min = 0.3;
  p.x_max = 0.9;
  p.y_min = -1;
  p.y_max = 1;
  ASSERT_TRUE(p.validate().ok());
  const cv::Point2d o = vis::to_pixel(p, 0.3, -1);
  const cv::Point2d ex = vis::to_pixel(p, 0.4, -1) - o;  // per 0.1 in x
  const cv::Point2d ey = vis::to_pixel(p, 0.3, 0) - o;   // per 1 in y
  EXPECT_GT(ex.x, 0);
  EXPECT_NEAR(ex.y, 0, 1e-9);
  EXPECT_LT(ey.y, 0);  // larger y = higher up = smaller row
  EXPECT_NEAR(ey.x, 0, 1e-9);
  for (double x : {0.3, 0.45, 0.61, 0.9, 1.5, -3.0}) {
    for (double y : {-1.0, -0.2, 0.0, 0.77, 1.0, 4.0}) {
      const cv::Point2d q = vis::to_pixel(p, x, y);
      const cv::Point2d expect = o + ex * ((x - 0.3) / 0.1) + ey * (y + 1);
      EXPECT_NEAR(q.x, expect.x, 1e-6) << x << "," << y;
      EXPECT_NEAR(q.y, expect.y, 1e-6) << x << "," << y;
    }
  }
  // The midpoint of the data range is the midpoint of the plot area.
  const cv::Rect area = vis::plot_area(p);
  const cv::Point2d mid = vis::to_pixel(p, 0.6, 0);
  EXPECT_NEAR(mid.x, area.x + (area.width - 1) / 2.0, 1e-9);
  EXPECT_NEAR(mid.y, area.y + (area.height - 1) / 2.0, 1e-9);
}

TEST(LinePlot, SeriesColourOnTheLineAndNowhereFarFromIt) {
  vis::PlotParams p;
  const cv::Point2d a_data(0.35, 0.6);
  const cv::Point2d b_data(0.95, 0.9);
  const cv::Mat img = vis::line_plot(p, {series({a_data, b_data})});
  ASSERT_EQ(img.type(), CV_8UC3);
  const cv::Scalar c = vis::series_color(0);
  const cv::Point2d a = vis::to_pixel(p, a_data.x, a_data.y);
  const cv::Point2d b = vis::to_pixel(p, b_data.x, b_data.y);
  EXPECT_TRUE(color_near(img, (a + b) * 0.5, c, 1));
  EXPECT_TRUE(color_near(img, a * 0.25 + b * 0.75, c, 1));

  // Every pixel of that colour is within a few px of the segment, or in the legend (lower-left
  // part of the plot area).
  const cv::Rect area = vis::plot_area(p);
  const cv::Rect legend_zone(area.x, area.y + area.height / 2, area.width / 2, area.height / 2);
  int on_line = 0;
  int in_legend = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      if (!is_color(img.at<cv::Vec3b>(y, x), c)) continue;
      const cv::Point2d q(x, y);
      if (distance_to_segment(q, a, b) <= 3.0) {
        ++on_line;
      } else if (legend_zone.contains(cv::Point(x, y))) {
        ++in_legend;
      } else {
        ADD_FAILURE() << "series colour at (" << x << "," << y << "), far from the line";
        return;
      }
    }
  }
  EXPECT_GT(on_line, static_cast<int>(cv::norm(b - a)));  // the whole segment is drawn
  EXPECT_GT(in_legend, 5);                                // the legend swatch
  // Nothing of the colour at a spot well away from the line.
  EXPECT_FALSE(color_near(img, vis::to_pixel(p, 0.6, 0.9), c, 4));
}

TEST(LinePlot, ClipsPointsOutsideTheRangeToThePlotArea) {
  vis::PlotParams p;  // no title, no axis labels: the margins hold only ticks and tick labels
  const double inf_ish = 1e300;
  const std::vector<vis::PlotSeries> s = {
      series({{0.5, 0.5}, {50, 0.5}}),                         // to the right
      series({{0.5, 0.5}, {0.5, -100}}),                       // down
      series({{0.5, 0.5}, {0.5, 100}}),                        // up
      series({{0.5, 0.5}, {-100, 0.5}}),                       // left
      series({{0.2, 0.8}, {inf_ish, -inf_ish}}, false, true),  // huge, with a marker far away
      series({{-inf_ish, 0.3}, {inf_ish, 0.3}}),               // crosses the whole area
      // Huge at both ends and diagonal: where it crosses the area is lost to rounding; it may be
      // left out, but must not draw over anything outside the area.
      series({{-inf_ish, -inf_ish}, {inf_ish, inf_ish}}),
  };
  const cv::Mat img = vis::line_plot(p, s);
  ASSERT_EQ(img.type(), CV_8UC3);
  const cv::Rect area = vis::plot_area(p);
  const int right = area.x + area.width - 1;
  const int bottom = area.y + area.height - 1;

  // The lines reach the edges of the area...
  EXPECT_TRUE(color_near(img, vis::to_pixel(p, 1.0, 0.5), vis::series_color(0), 1));
  EXPECT_TRUE(color_near(img, vis::to_pixel(p, 0.5, 0.02), vis::series_color(1), 1));
  EXPECT_TRUE(color_near(img, vis::to_pixel(p, 0.5, 1.0), vis::series_color(2), 1));
  EXPECT_TRUE(color_near(img, vis::to_pixel(p, 0.0, 0.5), vis::series_color(3), 1));
  EXPECT_TRUE(color_near(img, vis::to_pixel(p, 0.99, 0.3), vis::series_color(5), 1));
  EXPECT_TRUE(color_near(img, vis::to_pixel(p, 0.7, 0.3), vis::series_color(5), 1));
  // The segment towards (1e300, -1e300) keeps its direction (down-right through 0.5, 0.5).
  EXPECT_TRUE(color_near(img, vis::to_pixel(p, 0.9, 0.1), vis::series_color(4), 1));
  EXPECT_TRUE(color_near(img, vis::to_pixel(p, 0.2, 0.8), vis::series_color(4), 1));  // marker
  // The ill-conditioned diagonal is left out rather than drawn somewhere arbitrary.
  EXPECT_EQ(count_color(img, cv::Rect(area.x + area.width / 2, area.y, area.width / 2, area.height),
                        vis::series_color(6)),
            0);

  // ...but never go over the margins. Right margin and top band hold nothing at all.
  EXPECT_EQ(count_non_white(img, cv::Rect(right + 1, 0, img.cols - right - 1, bottom + 1)), 0);
  // (The top y tick label may reach up into the band, but only left of the area.)
  EXPECT_EQ(count_non_white(img, cv::Rect(area.x, 0, img.cols - area.x, area.y)), 0);
  // Bottom margin below x = 0.5 (midway between the ticks at 0.4 and 0.6) is empty.
  const int x05 = static_cast<int>(std::lround(vis::to_pixel(p, 0.5, 0).x));
  EXPECT_EQ(count_non_white(img, cv::Rect(x05 - 4, bottom + 1, 9, img.rows - bottom - 1)), 0);
  // Left margin beside y = 0.5 and y = 0.3 (midway between ticks) is empty.
  for (double y : {0.5, 0.3}) {
    const int py = static_cast<int>(std::lround(vis::to_pixel(p, 0, y).y));
    EXPECT_EQ(count_non_white(img, cv::Rect(0, py - 4, area.x, 9)), 0) << "y=" << y;
  }
  // No series colour anywhere outside the area.
  for (std::size_t i = 0; i < s.size(); ++i) {
    const cv::Scalar c = vis::series_color(i);
    EXPECT_EQ(count_color(img, cv::Rect(0, 0, img.cols, img.rows), c), count_color(img, area, c))
        << "series " << i;
  }
}

TEST(LinePlot, TwoSeriesGetTwoDifferentColours) {
  vis::PlotParams p;
  const cv::Mat img =
      vis::line_plot(p, {series({{0.1, 0.7}, {0.9, 0.7}}), series({{0.1, 0.9}, {0.9, 0.9}})});
  const cv::Vec3b first = img.at<cv::Vec3b>(cv::Point(vis::to_pixel(p, 0.5, 0.7)));
  const cv::Vec3b second = img.at<cv::Vec3b>(cv::Point(vis::to_pixel(p, 0.5, 0.9)));
  EXPECT_TRUE(is_color(first, vis::series_color(0)));
  EXPECT_TRUE(is_color(second, vis::series_color(1)));
  EXPECT_FALSE(is_color(first, vis::series_color(1)));
  EXPECT_FALSE(is_color(second, vis::series_color(0)));
  EXPECT_GT(cv::norm(cv::Vec3d(first) - cv::Vec3d(second)), 60.0);
}

TEST(LinePlot, PaletteHasDistinguishableColoursAndCycles) {
  ASSERT_GE(vis::kPlotPaletteSize, 8U);
  for (std::size_t i = 0; i < vis::kPlotPaletteSize; ++i) {
    const cv::Scalar a = vis::series_color(i);
    // Saturated: not grey, black or white (those are the axes, text, grid and background).
    const double hi = std::max({a[0], a[1], a[2]});
    const double lo = std::min({a[0], a[1], a[2]});
    // Saturated enough that no grey level (anti-aliased text, grid) passes for it.
    EXPECT_GT(hi - lo, 2.0 * kTolerance) << "colour " << i;
    for (std::size_t j = i + 1; j < vis::kPlotPaletteSize; ++j) {
      const cv::Scalar b = vis::series_color(j);
      EXPECT_GT(cv::norm(a - b), 60.0) << i << " vs " << j;
      bool distinct = false;
      for (int k = 0; k < 3; ++k) distinct = distinct || std::abs(a[k] - b[k]) > kTolerance;
      EXPECT_TRUE(distinct) << i << " vs " << j;
    }
    EXPECT_EQ(vis::series_color(i + vis::kPlotPaletteSize), a);
    // Anti-aliased edges (the colour blended with the white background or a grid line) never pass
    // for another series' colour.
    for (const cv::Scalar& bg : {cv::Scalar(255, 255, 255), cv::Scalar(225, 225, 225)}) {
      for (int step = 0; step <= 20; ++step) {
        const double k = step / 20.0;
        const cv::Scalar blend = a * (1 - k) + bg * k;
        const cv::Vec3b px(cv::saturate_cast<uchar>(blend[0]), cv::saturate_cast<uchar>(blend[1]),
                           cv::saturate_cast<uchar>(blend[2]));
        for (std::size_t j = 0; j < vis::kPlotPaletteSize; ++j) {
          if (j == i) continue;
          EXPECT_FALSE(is_color(px, vis::series_color(j))) << i << " blend " << k << " vs " << j;
        }
      }
    }
  }
}

TEST(LinePlot, LegendListsEverySeriesInTheLowerLeft) {
  vis::PlotParams p;
  std::vector<vis::PlotSeries> s;
  for (int i = 0; i < 3; ++i) {
    const double y = 0.75 + 0.08 * i;
    s.push_back(series({{0.6, y}, {0.95, y}}));
    s.back().label = "class " + std::to_string(i);
  }
  const cv::Mat img = vis::line_plot(p, s);
  const cv::Rect area = vis::plot_area(p);
  const cv::Rect lower_left(area.x, area.y + area.height / 2, area.width / 2, area.height / 2);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_GT(count_color(img, lower_left, vis::series_color(i)), 5) << "series " << i;
  }
  // The legend box holds the labels: dark text pixels in the lower-left, none of the series'
  // lines there.
  int dark = 0;
  for (int y = lower_left.y; y < lower_left.y + lower_left.height; ++y) {
    for (int x = lower_left.x + 2; x < lower_left.x + lower_left.width; ++x) {
      dark += is_black(img.at<cv::Vec3b>(y, x)) ? 1 : 0;
    }
  }
  EXPECT_GT(dark, 20);
  // Without series there is no legend: the lower-left holds only grid and the axes.
  const cv::Mat empty = vis::line_plot(p, {});
  int empty_dark = 0;
  for (int y = lower_left.y; y < lower_left.y + lower_left.height - 1; ++y) {
    for (int x = lower_left.x + 1; x < lower_left.x + lower_left.width; ++x) {
      empty_dark += is_black(empty.at<cv::Vec3b>(y, x)) ? 1 : 0;
    }
  }
  EXPECT_EQ(empty_dark, 0);
}

TEST(LinePlot, EmptySeriesListStillDrawsAxesAndTitle) {
  vis::PlotParams p;
  p.title = "Precision-recall, class person";
  p.x_label = "recall";
  p.y_label = "precision";
  const cv::Mat img = vis::line_plot(p, {});
  ASSERT_EQ(img.type(), CV_8UC3);
  const cv::Rect area = vis::plot_area(p);
  const cv::Rect title_band(0, 0, img.cols, area.y);
  EXPECT_GT(count_non_white(img, title_band), 100);
  // The title is centred: as many dark pixels left of the middle as right of it, roughly.
  const int left_half = count_non_white(img, cv::Rect(0, 0, img.cols / 2, area.y));
  const int right_half = count_non_white(img, cv::Rect(img.cols / 2, 0, img.cols / 2, area.y));
  EXPECT_GT(left_half, 30);
  EXPECT_GT(right_half, 30);

  // Axes: the full left column and bottom row of the area are black.
  int axis = 0;
  for (int y = area.y; y < area.y + area.height; ++y) {
    axis += is_black(img.at<cv::Vec3b>(y, area.x)) ? 1 : 0;
  }
  for (int x = area.x; x < area.x + area.width; ++x) {
    axis += is_black(img.at<cv::Vec3b>(area.y + area.height - 1, x)) ? 1 : 0;
  }
  EXPECT_EQ(axis, area.width + area.height);
  // Tick labels and axis labels in the margins; light grid lines inside the area.
  const int bottom = area.y + area.height;
  EXPECT_GT(count_non_white(img, cv::Rect(0, bottom, img.cols, img.rows - bottom)), 100);
  EXPECT_GT(count_non_white(img, cv::Rect(0, area.y, area.x, area.height)), 100);
  const cv::Vec3b grid = img.at<cv::Vec3b>(cv::Point(vis::to_pixel(p, 0.5, 0.6)));
  EXPECT_FALSE(is_white(grid));
  EXPECT_GT(grid[0], 180);  // light

  // Without a title the band is blank; without axis labels the margins hold less ink.
  vis::PlotParams bare;
  const cv::Mat plain = vis::line_plot(bare, {});
  const cv::Rect bare_area = vis::plot_area(bare);
  EXPECT_EQ(count_non_white(plain, cv::Rect(bare_area.x, 0, plain.cols - bare_area.x, bare_area.y)),
            0);
  EXPECT_LT(count_non_white(plain, cv::Rect(0, bare_area.y, bare_area.x, bare_area.height)),
            count_non_white(img, cv::Rect(0, area.y, area.x, area.height)));
}

TEST(LinePlot, StepModeDrawsHorizontalThenVertical) {
  vis::PlotParams p;
  const std::vector<cv::Point2d> pts = {{0.2, 0.4}, {0.8, 0.8}};
  const cv::Scalar c = vis::series_color(0);
  const cv::Mat step = vis::line_plot(p, {series(pts, true)});
  const cv::Mat straight = vis::line_plot(p, {series(pts, false)});

  const cv::Point2d horizontal = vis::to_pixel(p, 0.6, 0.4);  // on y = 0.4, left of x = 0.8
  const cv::Point2d vertical = vis::to_pixel(p, 0.8, 0.6);    // on x = 0.8, below y = 0.8
  const cv::Point2d diagonal = vis::to_pixel(p, 0.5, 0.6);    // on the straight line

  EXPECT_TRUE(color_near(step, horizontal, c, 1));
  EXPECT_TRUE(color_near(step, vertical, c, 1));
  EXPECT_FALSE(color_near(step, diagonal, c, 4));

  EXPECT_FALSE(color_near(straight, horizontal, c, 4));
  EXPECT_FALSE(color_near(straight, vertical, c, 4));
  EXPECT_TRUE(color_near(straight, diagonal, c, 1));
}

TEST(LinePlot, MarkersDrawAFilledCircleAtEachPoint) {
  vis::PlotParams p;
  const cv::Scalar c = vis::series_color(0);
  const cv::Point2d at = vis::to_pixel(p, 0.5, 0.7);
  const cv::Mat with = vis::line_plot(p, {series({{0.5, 0.7}}, false, true)});
  const cv::Mat without = vis::line_plot(p, {series({{0.5, 0.7}}, false, false)});
  EXPECT_TRUE(is_color(with.at<cv::Vec3b>(cv::Point(at)), c));
  EXPECT_GT(count_color(with, cv::Rect(cv::Point(at) - cv::Point(6, 6), cv::Size(13, 13)), c), 8);
  EXPECT_FALSE(color_near(without, at, c, 6));
}

TEST(LinePlot, NonFinitePointsBreakTheCurve) {
  vis::PlotParams p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const cv::Scalar c = vis::series_color(0);
  const cv::Mat img =
      vis::line_plot(p, {series({{0.1, 0.7}, {0.3, 0.7}, {nan, 0.7}, {0.7, 0.7}, {0.9, 0.7}})});
  EXPECT_TRUE(color_near(img, vis::to_pixel(p, 0.2, 0.7), c, 1));
  EXPECT_TRUE(color_near(img, vis::to_pixel(p, 0.8, 0.7), c, 1));
  EXPECT_FALSE(color_near(img, vis::to_pixel(p, 0.5, 0.7), c, 4));
}

TEST(LinePlot, InvalidParamsGiveAnEmptyImage) {
  vis::PlotParams p;
  p.width = 10;
  EXPECT_TRUE(vis::line_plot(p, {series({{0, 0}, {1, 1}})}).empty());
}

TEST(LinePlot, ImageSizesAtTheLimitsRender) {
  for (cv::Size sz : {cv::Size(200, 200), cv::Size(4000, 300), cv::Size(250, 4000)}) {
    vis::PlotParams p;
    p.title = "t";
    p.x_label = "x";
    p.y_label = "y";
    p.width = sz.width;
    p.height = sz.height;
    const cv::Mat img = vis::line_plot(p, {series({{0.5, 0.5}, {0.9, 0.9}})});
    ASSERT_EQ(img.size(), sz);
    const cv::Rect area = vis::plot_area(p);
    EXPECT_GT(area.width, sz.width / 3) << sz;
    EXPECT_GT(area.height, sz.height / 3) << sz;
    EXPECT_TRUE(color_near(img, vis::to_pixel(p, 0.7, 0.7), vis::series_color(0), 1)) << sz;
  }
}

TEST(LinePlot, LongTitleShrinksToFitTheWidth) {
  vis::PlotParams p;
  p.width = 240;
  p.title = "Confidence-threshold ablation, AP per class";
  const cv::Mat img = vis::line_plot(p, {});
  const cv::Rect area = vis::plot_area(p);
  EXPECT_GT(count_non_white(img, cv::Rect(0, 0, img.cols, area.y)), 50);
  // Nothing of it is cut off at the image's sides.
  EXPECT_EQ(count_non_white(img, cv::Rect(0, 0, 2, area.y)), 0);
  EXPECT_EQ(count_non_white(img, cv::Rect(img.cols - 2, 0, 2, area.y)), 0);
}

TEST(PlotParams, DefaultsAndLimitsAreValid) {
  vis::PlotParams p;
  EXPECT_TRUE(p.validate().ok());
  p.width = vis::kPlotMinSize;
  p.height = vis::kPlotMaxSize;
  p.x_ticks = 1;
  p.y_ticks = vis::kPlotMaxTicks;
  p.x_min = -1e6;
  p.x_max = -1e6 + 1e-3;
  EXPECT_TRUE(p.validate().ok()) << p.validate().error().message;
}

struct BadParams {
  const char* what;
  void (*apply)(vis::PlotParams&);
  const char* field;
  const char* expected;  // a fragment of the message that says what was expected
};

TEST(PlotParams, ValidateNamesTheFieldAndWhatWasExpected) {
  const std::vector<BadParams> cases = {
      {"x_max == x_min", [](vis::PlotParams& p) { p.x_max = p.x_min; }, "x_max", "> x_min"},
      {"x_max < x_min", [](vis::PlotParams& p) { p.x_min = 2; }, "x_max", "> x_min"},
      {"y_max < y_min", [](vis::PlotParams& p) { p.y_max = -1; }, "y_max", "> y_min"},
      {"x_min NaN", [](vis::PlotParams& p) { p.x_min = std::numeric_limits<double>::quiet_NaN(); },
       "x_min", "finite"},
      {"y_min NaN", [](vis::PlotParams& p) { p.y_min = std::numeric_limits<double>::quiet_NaN(); },
       "y_min", "finite"},
      {"y_max inf", [](vis::PlotParams& p) { p.y_max = std::numeric_limits<double>::infinity(); },
       "y_max", "finite"},
      {"x_max -inf", [](vis::PlotParams& p) { p.x_max = -std::numeric_limits<double>::infinity(); },
       "x_max", "finite"},
      {"span overflows",
       [](vis::PlotParams& p) {
         p.x_min = -1e308;
         p.x_max = 1e308;
       },
       "x_max - x_min", "finite"},
      {"tiny width", [](vis::PlotParams& p) { p.width = 10; }, "width", "200..4000"},
      {"width 199", [](vis::PlotParams& p) { p.width = 199; }, "width", "200..4000"},
      {"huge height", [](vis::PlotParams& p) { p.height = 100000; }, "height", "200..4000"},
      {"negative height", [](vis::PlotParams& p) { p.height = -5; }, "height", "200..4000"},
      {"no x ticks", [](vis::PlotParams& p) { p.x_ticks = 0; }, "x_ticks", "1..20"},
      {"too many y ticks", [](vis::PlotParams& p) { p.y_ticks = 21; }, "y_ticks", "1..20"},
  };
  for (const BadParams& c : cases) {
    vis::PlotParams p;
    c.apply(p);
    const evfuse::Status st = p.validate();
    ASSERT_FALSE(st.ok()) << c.what;
    EXPECT_NE(st.error().message.find(c.field), std::string::npos)
        << c.what << ": " << st.error().message;
    EXPECT_NE(st.error().message.find(c.expected), std::string::npos)
        << c.what << ": " << st.error().message;
  }
}

TEST(PlotTicks, LabelsHaveAtMostTwoDecimalsWithoutTrailingZeros) {
  EXPECT_EQ(vis::format_tick_label(0), "0");
  EXPECT_EQ(vis::format_tick_label(0.25), "0.25");
  EXPECT_EQ(vis::format_tick_label(1), "1");
  EXPECT_EQ(vis::format_tick_label(0.3), "0.3");
  EXPECT_EQ(vis::format_tick_label(0.1 + 0.2), "0.3");
  EXPECT_EQ(vis::format_tick_label(0.9000000001), "0.9");
  EXPECT_EQ(vis::format_tick_label(0.456), "0.46");
  EXPECT_EQ(vis::format_tick_label(100), "100");
  EXPECT_EQ(vis::format_tick_label(-2.5), "-2.5");
  EXPECT_EQ(vis::format_tick_label(-0.001), "0");
  EXPECT_EQ(vis::format_tick_label(1e-17), "0");
}

}  // namespace
