#include "evfuse/calib/photometric.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "util.hpp"

namespace evfuse::calib {

namespace {

constexpr int kMaxParams = 8;
using Vec8 = cv::Vec<double, kMaxParams>;
using Mat8 = cv::Matx<double, kMaxParams, kMaxParams>;

// One interval at one level: support points (normalised event coords) and blurred images.
struct LevelInterval {
  std::vector<cv::Point2d> x;  // normalised event coordinates
  std::vector<double> e;       // blurred event image at x
  cv::Mat d, dx, dy;           // blurred RGB change and its gradients (scaled RGB px)
};

// Samples d, dx, dy bilinearly at (u, v); false outside the image.
bool sample3(const LevelInterval& li, double u, double v, double out[3]) {
  const int w = li.d.cols, h = li.d.rows;
  if (!(u >= 0 && v >= 0 && u < w - 1.001 && v < h - 1.001)) return false;
  const int x0 = static_cast<int>(u), y0 = static_cast<int>(v);
  const double fx = u - x0, fy = v - y0;
  const cv::Mat* m[3] = {&li.d, &li.dx, &li.dy};
  for (int k = 0; k < 3; ++k) {
    const float* r0 = m[k]->ptr<float>(y0) + x0;
    const float* r1 = m[k]->ptr<float>(y0 + 1) + x0;
    out[k] = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
  }
  return true;
}

// The warp in normalised coordinates: h maps (a, b, 1) to scaled RGB px; h(2, 2) = 1.
struct Warp {
  Mat3 h;
  int params;  // 6 (affine) or 8 (homography)

  void apply_to(const cv::Point2d& x, double& u, double& v, double& den) const {
    den = h(2, 0) * x.x + h(2, 1) * x.y + 1.0;
    u = (h(0, 0) * x.x + h(0, 1) * x.y + h(0, 2)) / den;
    v = (h(1, 0) * x.x + h(1, 1) * x.y + h(1, 2)) / den;
  }
  Warp plus(const Vec8& d) const {
    Warp w = *this;
    for (int i = 0; i < params; ++i) w.h.val[i] += d[i];
    return w;
  }
};

struct Accum {
  Mat8 jtj = Mat8::zeros();
  Vec8 jtr = Vec8::all(0);
  double cost = 0;  // sum_k (|e|^2 - <e,dw>^2 / |dw|^2)
  double e2 = 0;    // sum |e|^2
};

// Cost (with optimal gains) and, when `with_jacobian`, the normal equations.
Accum evaluate(const std::vector<LevelInterval>& levels, const Warp& w, bool with_jacobian) {
  Accum acc;
  std::vector<std::array<double, 3>> s;
  std::vector<char> in;
  for (const auto& li : levels) {
    const std::size_t n = li.x.size();
    s.resize(n);
    in.assign(n, 0);
    double ed = 0, dd = 0, ee = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double u = 0, v = 0, den = 0;
      w.apply_to(li.x[i], u, v, den);
      in[i] = sample3(li, u, v, s[i].data()) ? 1 : 0;
      if (in[i] == 0) s[i] = {0, 0, 0};
      ed += li.e[i] * s[i][0];
      dd += s[i][0] * s[i][0];
      ee += li.e[i] * li.e[i];
    }
    acc.e2 += ee;
    if (dd < 1e-20) {
      acc.cost += ee;
      continue;
    }
    const double g = ed / dd;
    acc.cost += ee - ed * ed / dd;
    if (!with_jacobian) continue;
    for (std::size_t i = 0; i < n; ++i) {
      if (in[i] == 0) continue;
      double u = 0, v = 0, den = 0;
      w.apply_to(li.x[i], u, v, den);
      const double a = li.x[i].x / den, b = li.x[i].y / den, c = 1.0 / den;
      const double gx = g * s[i][1], gy = g * s[i][2];
      Vec8 j(gx * a, gx * b, gx * c, gy * a, gy * b, gy * c, 0, 0);
      if (w.params == 8) {
        j[6] = -(gx * u + gy * v) * a;
        j[7] = -(gx * u + gy * v) * b;
      }
      const double r = li.e[i] - g * s[i][0];
      acc.jtj += j * j.t();
      acc.jtr += j * r;
    }
  }
  return acc;
}

// Largest motion, in full RGB px, of the event-image corners and centre between two warps.
double motion_px(const Warp& a, const Warp& b, double rgb_scale) {
  static const cv::Point2d probes[5] = {{-1, -0.75}, {1, -0.75}, {-1, 0.75}, {1, 0.75}, {0, 0}};
  double m = 0;
  for (const auto& p : probes) {
    double ua = 0, va = 0, da = 0, ub = 0, vb = 0, db = 0;
    a.apply_to(p, ua, va, da);
    b.apply_to(p, ub, vb, db);
    m = std::max(m, std::hypot(ua - ub, va - vb) / rgb_scale);
  }
  return m;
}

}  // namespace

config::Issues PhotometricRefiner::Params::validate() const {
  config::Issues issues;
  if (sigmas_px.empty()) issues.push_back({"photometric.sigmas_px", "expected at least one"});
  for (double s : sigmas_px) config::require_range(issues, "photometric.sigmas_px", s, 0.3, 50);
  config::require_range(issues, "photometric.iterations", iterations, 1, 1000);
  config::require_range(issues, "photometric.rgb_scale", rgb_scale, 0.05, 1.0);
  config::require_range(issues, "photometric.gamma", gamma, 0.1, 5.0);
  config::require_range(issues, "photometric.log_eps", log_eps, 1e-6, 1.0);
  config::require_range(issues, "photometric.max_intervals", max_intervals, 1, 10'000);
  config::require_range(issues, "photometric.min_intervals", min_intervals, 1, 10'000);
  config::require_range(issues, "photometric.hot_pixel_fraction", hot_pixel_fraction, 0.0, 1.0);
  config::require_positive(issues, "photometric.max_change_px", max_change_px);
  config::require_range(issues, "photometric.min_correlation", min_correlation, 0.0, 1.0);
  config::require_positive(issues, "photometric.tolerance_px", tolerance_px);
  return issues;
}

PhotometricRefiner::PhotometricRefiner(const Params& params) : params_(params) {
  detail::throw_if_invalid(params_.validate());
}

void PhotometricRefiner::log_image(const cv::Mat& frame, cv::Mat& out) const {
  cv::Mat lut(1, 256, CV_32F);
  for (int v = 0; v < 256; ++v) {
    lut.at<float>(v) = static_cast<float>(std::pow(v / 255.0, params_.gamma));
  }
  cv::Mat lin, grey;
  cv::Mat idx;
  frame.convertTo(idx, CV_8U);
  cv::LUT(idx, lut, lin);
  if (lin.channels() == 3) {
    cv::transform(lin, grey, cv::Matx13f(0.114f, 0.587f, 0.299f));
  } else {
    grey = lin;
  }
  cv::Mat small;
  if (params_.rgb_scale < 1.0) {
    cv::resize(grey, small, cv::Size(), params_.rgb_scale, params_.rgb_scale, cv::INTER_AREA);
  } else {
    small = grey;
  }
  small += static_cast<float>(params_.log_eps);
  cv::log(small, out);
}

void PhotometricRefiner::unshake(const cv::Mat& log_img, cv::Point2d shift, cv::Mat& out) const {
  const double f = params_.rgb_scale;
  const cv::Matx23d m(1, 0, shift.x * f, 0, 1, shift.y * f);
  cv::warpAffine(log_img, out, m, log_img.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
}

PhotometricRefiner::Result PhotometricRefiner::process(
    geometry::TransformModel model, const std::vector<PhotometricInterval>& intervals,
    const Mat3& initial, cv::Size event_size) const {
  Result res;
  res.transform = initial;
  res.intervals = static_cast<int>(intervals.size());
  if (res.intervals < params_.min_intervals) {
    res.reason = "too few intervals (" + std::to_string(res.intervals) + " < " +
                 std::to_string(params_.min_intervals) + ")";
    return res;
  }
  res.ran = true;
  // Hot pixels: active in too many intervals.
  cv::Mat active = cv::Mat::zeros(event_size, CV_32F);
  for (const auto& iv : intervals) {
    cv::Mat nz;
    cv::compare(cv::abs(iv.events), 0, nz, cv::CMP_GT);
    cv::add(active, 1.0, active, nz);
  }
  cv::Mat hot;
  cv::compare(active, params_.hot_pixel_fraction * res.intervals, hot, cv::CMP_GT);
  if (params_.hot_pixel_fraction >= 1.0) hot.setTo(0);

  const double f = params_.rgb_scale;
  const Mat3 s(f, 0, 0.5 * f - 0.5, 0, f, 0.5 * f - 0.5, 0, 0, 1);
  const double L = 0.5 * std::max(event_size.width, event_size.height);
  const double cx = 0.5 * (event_size.width - 1), cy = 0.5 * (event_size.height - 1);
  const Mat3 n(1 / L, 0, -cx / L, 0, 1 / L, -cy / L, 0, 0, 1);
  Warp w{s * initial * n.inv(), model == geometry::TransformModel::kAffine ? 6 : 8};
  w.h *= 1.0 / w.h(2, 2);
  const Warp start = w;

  std::vector<LevelInterval> lv(intervals.size());
  for (std::size_t level = 0; level < params_.sigmas_px.size(); ++level) {
    const double sigma = params_.sigmas_px[level];
    const double scale = std::sqrt(std::abs(w.h(0, 0) * w.h(1, 1) - w.h(0, 1) * w.h(1, 0))) / L;
    const int stride = std::max(1, static_cast<int>(sigma / 1.5));
    for (std::size_t k = 0; k < intervals.size(); ++k) {
      LevelInterval& li = lv[k];
      cv::Mat ev = intervals[k].events.clone();
      ev.setTo(0, hot);
      cv::Mat eb;
      cv::GaussianBlur(ev, eb, cv::Size(), sigma);
      cv::GaussianBlur(intervals[k].rgb_change, li.d, cv::Size(), std::max(0.3, sigma * scale));
      cv::Sobel(li.d, li.dx, CV_32F, 1, 0, 3, 1.0 / 8);
      cv::Sobel(li.d, li.dy, CV_32F, 0, 1, 3, 1.0 / 8);
      double emax = 0, dmax = 0;
      cv::minMaxLoc(cv::abs(eb), nullptr, &emax);
      cv::minMaxLoc(cv::abs(li.d), nullptr, &dmax);
      li.x.clear();
      li.e.clear();
      for (int y = 0; y < event_size.height; y += stride) {
        for (int x = 0; x < event_size.width; x += stride) {
          const cv::Point2d xn((x - cx) / L, (y - cy) / L);
          const double e = eb.at<float>(y, x);
          double u = 0, v = 0, den = 0, smp[3] = {0, 0, 0};
          w.apply_to(xn, u, v, den);
          const bool in = sample3(li, u, v, smp);
          if (std::abs(e) > 0.02 * emax || (in && std::abs(smp[0]) > 0.02 * dmax)) {
            li.x.push_back(xn);
            li.e.push_back(e);
          }
        }
      }
    }
    const bool finest = level + 1 == params_.sigmas_px.size();
    if (finest) {
      const Accum a0 = evaluate(lv, start, false);
      res.correlation_start = a0.e2 > 0 ? std::sqrt(std::max(0.0, 1 - a0.cost / a0.e2)) : 0;
    }
    for (int it = 0; it < params_.iterations; ++it) {
      const Accum a = evaluate(lv, w, true);
      Mat8 m = a.jtj;
      for (int i = 0; i < kMaxParams; ++i) m(i, i) = i < w.params ? m(i, i) * 1.001 + 1e-12 : 1.0;
      Vec8 d;
      if (!cv::solve(m, a.jtr, d, cv::DECOMP_CHOLESKY)) break;
      bool accepted = false;
      for (int half = 0; half < 5 && !accepted; ++half, d *= 0.5) {
        const Warp cand = w.plus(d);
        if (evaluate(lv, cand, false).cost < a.cost) {
          const double moved = motion_px(cand, w, f);
          w = cand;
          accepted = true;
          ++res.iterations;
          if (moved < params_.tolerance_px) it = params_.iterations;
        }
      }
      if (!accepted) break;
    }
    if (finest) {
      const Accum a1 = evaluate(lv, w, false);
      res.correlation_final = a1.e2 > 0 ? std::sqrt(std::max(0.0, 1 - a1.cost / a1.e2)) : 0;
    }
  }
  Mat3 t = s.inv() * w.h * n;
  t *= 1.0 / t(2, 2);
  res.transform = t;
  res.change_px = compare_transforms(t, initial, event_size).mean_px;
  if (res.change_px > params_.max_change_px) {
    res.reason = "moved " + std::to_string(res.change_px) + " px > max_change_px";
  } else if (res.correlation_final < params_.min_correlation) {
    res.reason =
        "final correlation " + std::to_string(res.correlation_final) + " < min_correlation";
  } else {
    res.accepted = true;
  }
  return res;
}

}  // namespace evfuse::calib
