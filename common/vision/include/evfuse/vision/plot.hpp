#pragma once
/// @file
/// @brief Small line-chart renderer for PNG reports (precision-recall curves, threshold
/// ablations), drawn with OpenCV only.
///
/// Layout: the image is a white canvas with a plot area inset by margins that hold the title
/// (top band), the y tick labels and the rotated y label (left), and the x tick labels and the x
/// label (bottom). Margins grow with the image size and with the widest y tick label, so
/// to_pixel() and plot_area() depend on every field of PlotParams; both use exactly the mapping
/// line_plot() draws with.

#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/core/result.hpp"

namespace evfuse::vision {

/// @brief One curve of a chart.
struct PlotSeries {
  std::string label;                ///< Legend text.
  std::vector<cv::Point2d> points;  ///< Data coordinates, drawn in the given order; a point
                                    ///< with a non-finite coordinate breaks the curve.
  bool step = false;     ///< Draw as a right-continuous step curve (PR envelopes): from each
                         ///< point horizontally to the next x, then vertically to the next y.
  bool markers = false;  ///< Small filled circle at each point.
};

/// @brief Axes, labels and image size of a chart.
struct PlotParams {
  std::string title;    ///< Centred in the top band; empty = none.
  std::string x_label;  ///< Below the x tick labels; empty = none.
  std::string y_label;  ///< Rotated, left of the y tick labels; empty = none.
  double x_min = 0;     ///< Data value at the left edge of the plot area.
  double x_max = 1;     ///< Data value at the right edge of the plot area.
  double y_min = 0;     ///< Data value at the bottom edge of the plot area.
  double y_max = 1;     ///< Data value at the top edge of the plot area.
  int x_ticks = 5;      ///< Intervals between labelled x ticks (x_ticks + 1 labels).
  int y_ticks = 5;      ///< Intervals between labelled y ticks (y_ticks + 1 labels).
  int width = 800;      ///< Pixels of the whole image.
  int height = 600;     ///< Pixels of the whole image.

  /// @brief Checks the fields: ranges finite with max > min (and a finite max - min), width and
  /// height 200..4000 px, ticks 1..20. The error names the first offending field and what was
  /// expected.
  Status validate() const;
};

/// @brief Smallest accepted image side, pixels.
inline constexpr int kPlotMinSize = 200;
/// @brief Largest accepted image side, pixels.
inline constexpr int kPlotMaxSize = 4000;
/// @brief Most tick intervals per axis.
inline constexpr int kPlotMaxTicks = 20;
/// @brief Number of colours in the series palette; series beyond it reuse colours cyclically.
inline constexpr std::size_t kPlotPaletteSize = 10;

/// @brief BGR colour of series `index` (palette entry index % kPlotPaletteSize). The palette
/// holds saturated, mutually distinguishable colours, none of them grey, black or white.
cv::Scalar series_color(std::size_t index);

/// @brief A tick value as printed on the axes: at most 2 decimals, trailing zeros and a trailing
/// point removed ("0", "0.25", "0.3", "1", "-2.5"); "-0" is printed as "0".
std::string format_tick_label(double value);

/// @brief The plot area in image pixels: its top-left pixel is to_pixel(x_min, y_max), its
/// bottom-right pixel to_pixel(x_max, y_min). Meaningful only when params.validate() is ok.
cv::Rect plot_area(const PlotParams& params);

/// @brief The pixel of data point (x, y) for these params (the same mapping line_plot() uses),
/// for tests and overlays. Linear in x and y; y grows upward. Meaningful only when
/// params.validate() is ok.
cv::Point2d to_pixel(const PlotParams& params, double x, double y);

/// @brief Renders the chart as CV_8UC3 (width x height): white background, light grid lines at
/// the ticks, black left and bottom axes with labelled ticks, axis labels, title, one palette
/// colour per series (anti-aliased lines 2 px wide), and a legend box in the lower-left corner
/// inside the plot area listing colour and label of every series. Everything a series draws is
/// clipped to the plot area, so points outside the ranges never reach the margins. A slanted
/// segment with both ends astronomically far outside the ranges (over 1e12 px away) is left
/// out, as rounding has lost where it crosses the area; horizontal and vertical ones are kept.
/// Returns an empty cv::Mat when params.validate() fails.
cv::Mat line_plot(const PlotParams& params, const std::vector<PlotSeries>& series);

}  // namespace evfuse::vision
