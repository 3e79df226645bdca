#include "evfuse/sim/renderer.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "evfuse/sim/raster.hpp"

namespace evfuse::sim {

namespace {

using Poly = std::vector<cv::Point2d>;

constexpr float kShadowFactor = 0.45f;

float hash01(std::int64_t i, std::int64_t j, std::uint64_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL ^
                    static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4FULL ^ seed;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 29;
  return static_cast<float>(h >> 40) / static_cast<float>(1ULL << 24);
}

/// World coordinates of every pixel of a view (CV_64FC2).
cv::Mat world_grid(const View& v) {
  const Mat3 inv = v.world_to_image.inv();
  cv::Mat grid(v.size, CV_64FC2);
  for (int y = 0; y < v.size.height; ++y) {
    auto* row = grid.ptr<cv::Vec2d>(y);
    for (int x = 0; x < v.size.width; ++x) {
      const cv::Point2d w = geometry::apply(inv, {static_cast<double>(x), static_cast<double>(y)});
      row[x] = {w.x, w.y};
    }
  }
  return grid;
}

template <int C>
void paint_ground(const Scene& s, const View& v, const cv::Mat& grid, cv::Mat& albedo) {
  albedo.create(v.size, CV_MAKETYPE(CV_32F, C));
  albedo.setTo(0);
  for (const auto& p : s.ground) {
    const Poly img = geometry::apply(v.world_to_image, p.poly);
    rasterize(img, v.size, [&](int x, int y, float a) {
      auto* px = albedo.ptr<float>(y) + static_cast<std::ptrdiff_t>(x) * C;
      for (int c = 0; c < C; ++c) px[c] += a * ((C == 1 ? p.grey : p.bgr[c]) - px[c]);
    });
  }
  const std::uint64_t seed = s.params.seed;
  for (int y = 0; y < v.size.height; ++y) {
    const auto* g = grid.ptr<cv::Vec2d>(y);
    auto* px = albedo.ptr<float>(y);
    for (int x = 0; x < v.size.width; ++x) {
      const float n = 0.6f * value_noise(g[x][0], g[x][1], 22, seed) +
                      0.4f * value_noise(g[x][0], g[x][1], 90, seed + 1);
      for (int c = 0; c < C; ++c) px[x * C + c] *= 1 + 0.14f * n;
    }
  }
}

cv::Mat light_pools(const Scene& s, const View& v, const cv::Mat& grid) {
  cv::Mat pools(v.size, CV_32FC1, cv::Scalar(0));
  for (int y = 0; y < v.size.height; ++y) {
    const auto* g = grid.ptr<cv::Vec2d>(y);
    auto* row = pools.ptr<float>(y);
    for (int x = 0; x < v.size.width; ++x) {
      double sum = 0;
      for (const auto& l : s.street_lights) {
        const double dx = g[x][0] - l.position.x;
        const double dy = g[x][1] - l.position.y;
        const double d2 = (dx * dx + dy * dy) / (l.sigma * l.sigma);
        if (d2 < 16) sum += l.power * std::exp(-0.5 * d2);
      }
      row[x] = static_cast<float>(sum);
    }
  }
  return pools;
}

Poly shadow_hull(const Poly& base, cv::Point2d offset) {
  std::vector<cv::Point2f> pts;
  for (const auto& p : base) {
    pts.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
    pts.emplace_back(static_cast<float>(p.x + offset.x), static_cast<float>(p.y + offset.y));
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(pts, hull);
  Poly out;
  for (const auto& p : hull) out.emplace_back(p.x, p.y);
  return out;
}

Poly beam(const SceneObject& o, double t, double from, double to, double w0, double w1) {
  const double h = o.length / 2;
  return o.to_world({{h + from, -w0 / 2}, {h + to, -w1 / 2}, {h + to, w1 / 2}, {h + from, w0 / 2}},
                    t);
}

bool far_outside(const Poly& img, cv::Size size) {
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& p : img) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return x1 < -2 || y1 < -2 || x0 > size.width + 1 || y0 > size.height + 1;
}

}  // namespace

float value_noise(double x, double y, double cell, std::uint64_t seed) {
  const double fx = x / cell;
  const double fy = y / cell;
  const double ix = std::floor(fx);
  const double iy = std::floor(fy);
  const auto i = static_cast<std::int64_t>(ix);
  const auto j = static_cast<std::int64_t>(iy);
  auto smooth = [](double u) { return u * u * (3 - 2 * u); };
  const double u = smooth(fx - ix);
  const double w = smooth(fy - iy);
  const double a = hash01(i, j, seed), b = hash01(i + 1, j, seed);
  const double c = hash01(i, j + 1, seed), d = hash01(i + 1, j + 1, seed);
  const double v = (a * (1 - u) + b * u) * (1 - w) + (c * (1 - u) + d * u) * w;
  return static_cast<float>(2 * v - 1);
}

Renderer::Renderer(const Scene& scene, const View& view) : scene_(scene), view_(view) {
  const cv::Mat grid = world_grid(view_);
  if (view_.channels == 3) {
    paint_ground<3>(scene_, view_, grid, albedo_);
  } else {
    paint_ground<1>(scene_, view_, grid, albedo_);
  }
  if (scene_.street_lights_on) pools_ = light_pools(scene_, view_, grid);
}

Mat3 Renderer::world_to_image(cv::Point2d shake) const {
  return translation(shake.x, shake.y) * view_.world_to_image;
}

void Renderer::select_layers(cv::Point2d shake) {
  if (shake.x == 0 && shake.y == 0) {
    albedo_now_ = &albedo_;
    pools_now_ = &pools_;
    return;
  }
  const cv::Matx23d m(1, 0, shake.x, 0, 1, shake.y);
  cv::warpAffine(albedo_, albedo_shaken_, m, albedo_.size(), cv::INTER_LINEAR,
                 cv::BORDER_REPLICATE);
  if (!pools_.empty()) {
    cv::warpAffine(pools_, pools_shaken_, m, pools_.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  }
  albedo_now_ = &albedo_shaken_;
  pools_now_ = &pools_shaken_;
}

void Renderer::render(double t, cv::Point2d shake, cv::Mat& out) {
  select_layers(shake);
  if (view_.channels == 3) {
    render_impl<3>(t, shake, out);
  } else {
    render_impl<1>(t, shake, out);
  }
}

template <int C>
void Renderer::render_impl(double t, cv::Point2d shake, cv::Mat& out) {
  const Scene& s = scene_;
  const cv::Mat& albedo = *albedo_now_;
  const cv::Mat& pools = *pools_now_;
  const bool lit = !pools.empty();
  const auto ambient = static_cast<float>(s.ambient);
  const auto f = static_cast<float>(s.flicker(t));
  const cv::Size size = view_.size;
  const Mat3 h = world_to_image(shake);
  out.create(size, CV_MAKETYPE(CV_32F, C));
  for (int y = 0; y < size.height; ++y) {
    const float* a = albedo.ptr<float>(y);
    const float* p = lit ? pools.ptr<float>(y) : nullptr;
    float* o = out.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      const float light = lit ? ambient + f * p[x] : ambient;
      for (int c = 0; c < C; ++c) o[x * C + c] = a[x * C + c] * light;
    }
  }
  auto illumination = [&](int x, int y) {
    return lit ? ambient + f * pools.ptr<float>(y)[x] : ambient;
  };
  auto add_scaled_albedo = [&](const Poly& world, float k) {
    const Poly img = geometry::apply(h, world);
    if (far_outside(img, size)) return;
    rasterize(img, size, [&](int x, int y, float a) {
      const float* al = albedo.ptr<float>(y) + static_cast<std::ptrdiff_t>(x) * C;
      float* o = out.ptr<float>(y) + static_cast<std::ptrdiff_t>(x) * C;
      for (int c = 0; c < C; ++c) o[c] += a * k * al[c];
    });
  };
  auto darken = [&](const Poly& world) {
    const Poly img = geometry::apply(h, world);
    if (far_outside(img, size)) return;
    rasterize(img, size, [&](int x, int y, float a) {
      float* o = out.ptr<float>(y) + static_cast<std::ptrdiff_t>(x) * C;
      const float k = 1 - a * (1 - kShadowFactor);
      for (int c = 0; c < C; ++c) o[c] *= k;
    });
  };
  auto paint = [&](const Poly& world, const cv::Vec3f& bgr, float grey, bool emissive) {
    const Poly img = geometry::apply(h, world);
    if (far_outside(img, size)) return;
    rasterize(img, size, [&](int x, int y, float a) {
      float* o = out.ptr<float>(y) + static_cast<std::ptrdiff_t>(x) * C;
      if (emissive) {
        for (int c = 0; c < C; ++c) o[c] += a * (C == 1 ? grey : bgr[c]);
        return;
      }
      const float light = illumination(x, y);
      for (int c = 0; c < C; ++c) o[c] += a * ((C == 1 ? grey : bgr[c]) * light - o[c]);
    });
  };
  if (s.beam_near > 0) {
    for (const auto& obj : s.objects) {
      if (!obj.has_lights || obj.parked || obj.cls == ObjectClass::kTrailer) continue;
      const double w = obj.width;
      add_scaled_albedo(beam(obj, t, 0, 900, w, 2.4 * w), static_cast<float>(s.beam_near));
      add_scaled_albedo(beam(obj, t, 900, 2200, 2.4 * w, 3.4 * w), static_cast<float>(s.beam_far));
    }
  }
  const bool shadows = s.params.shadows && s.params.illumination == Illumination::kDay;
  if (shadows) {
    for (const auto& obj : s.objects) {
      darken(shadow_hull(obj.footprint(t), s.shadow_per_cm * obj.height));
    }
    for (const auto& w : s.wigglers) {
      if (!w.flag) darken(shadow_hull(w.polygons(t, s.params.wiggle)[0], s.shadow_per_cm * 500));
    }
  }
  for (const auto& obj : s.objects) {
    for (const auto& part : obj.parts)
      paint(obj.to_world(part.poly, t), part.bgr, part.grey, false);
    if (!s.lights_on) continue;
    for (const auto& l : obj.lights) paint(obj.to_world(l.poly, t), l.bgr, l.grey, true);
  }
  for (const auto& w : s.wigglers) {
    const auto polys = w.polygons(t, s.params.wiggle);
    const auto grey = [](const cv::Vec3f& c) {
      return 0.114f * c[0] + 0.587f * c[1] + 0.299f * c[2];
    };
    paint(polys[0], w.bgr, grey(w.bgr), false);
    if (polys.size() > 1) paint(polys[1], w.bgr_inner, grey(w.bgr_inner), false);
  }
  if (s.street_lights_on) {
    const cv::Vec3f lamp{2.2f * f, 2.6f * f, 3.0f * f};
    for (const auto& l : s.street_lights) {
      std::vector<cv::Point2d> head;
      for (int k = 0; k < 10; ++k) {
        const double a = 2 * CV_PI * k / 10;
        head.push_back(l.position + cv::Point2d{35 * std::cos(a), 35 * std::sin(a)});
      }
      paint(head, lamp, 0.114f * lamp[0] + 0.587f * lamp[1] + 0.299f * lamp[2], true);
    }
  }
}

}  // namespace evfuse::sim
