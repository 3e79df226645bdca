#include "evfuse/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace evfuse::sim {

namespace {

using Poly = std::vector<cv::Point2d>;
using Rng = std::mt19937_64;

constexpr double kPi = 3.14159265358979323846;

Patch patch(Poly poly, cv::Vec3f bgr) {
  const float grey = 0.114f * bgr[0] + 0.587f * bgr[1] + 0.299f * bgr[2];
  return {std::move(poly), bgr, grey};
}

Poly rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

Poly ellipse(double cx, double cy, double rx, double ry, int n) {
  Poly p;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * kPi * k / n;
    p.push_back({cx + rx * std::cos(a), cy + ry * std::sin(a)});
  }
  return p;
}

double uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

int pick(Rng& rng, int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); }

cv::Vec3f pick_colour(Rng& rng, const std::vector<cv::Vec3f>& palette) {
  return palette[static_cast<std::size_t>(pick(rng, static_cast<int>(palette.size())))];
}

const std::vector<cv::Vec3f> kCarColours = {
    {0.72f, 0.72f, 0.72f}, {0.04f, 0.04f, 0.045f}, {0.42f, 0.43f, 0.44f}, {0.06f, 0.06f, 0.50f},
    {0.45f, 0.16f, 0.05f}, {0.12f, 0.12f, 0.13f},  {0.10f, 0.30f, 0.12f}, {0.15f, 0.45f, 0.60f}};
const std::vector<cv::Vec3f> kClothes = {{0.05f, 0.05f, 0.06f}, {0.60f, 0.20f, 0.10f},
                                         {0.10f, 0.15f, 0.55f}, {0.70f, 0.70f, 0.68f},
                                         {0.10f, 0.40f, 0.20f}, {0.30f, 0.25f, 0.20f}};
const cv::Vec3f kGlass{0.05f, 0.05f, 0.06f};
const cv::Vec3f kHeadlight{3.0f, 3.0f, 3.0f};
const cv::Vec3f kTaillight{0.05f, 0.05f, 1.6f};

/// Local rectangle along the object: x from a to b (fractions of length), half-width w (fraction).
Poly band(double length, double width, double a, double b, double w) {
  return rect(a * length, -w * width / 2, b * length, w * width / 2);
}

void add_vehicle_lights(SceneObject& o, bool tail) {
  const double l = o.length;
  const double w = o.width;
  // Glow around the lamps (lens blur, scattering): a dim halo before the lamps themselves.
  o.lights.push_back(patch(rect(0.40 * l, -0.55 * w, 0.5 * l + 40, 0.55 * w), kHeadlight * 0.08f));
  o.lights.push_back(patch(rect(0.47 * l, 0.25 * w, 0.5 * l, 0.45 * w), kHeadlight));
  o.lights.push_back(patch(rect(0.47 * l, -0.45 * w, 0.5 * l, -0.25 * w), kHeadlight));
  if (tail) {
    o.lights.push_back(patch(rect(-0.5 * l, 0.28 * w, -0.48 * l, 0.46 * w), kTaillight));
    o.lights.push_back(patch(rect(-0.5 * l, -0.46 * w, -0.48 * l, -0.28 * w), kTaillight));
  }
  o.has_lights = true;
}

void build_car(SceneObject& o, Rng& rng) {
  o.length = uniform(rng, 400, 490);
  o.width = uniform(rng, 172, 192);
  o.height = 150;
  const double l = o.length, w = o.width;
  const cv::Vec3f body = pick_colour(rng, kCarColours);
  o.parts.push_back(patch(band(l, w, -0.5, 0.5, 1.0), body));
  o.parts.push_back(patch(band(l, w, 0.08, 0.22, 0.86), kGlass));
  o.parts.push_back(patch(band(l, w, -0.28, 0.08, 0.84), body * 0.8f));
  o.parts.push_back(patch(band(l, w, -0.40, -0.28, 0.82), kGlass));
  add_vehicle_lights(o, true);
}

void build_bus(SceneObject& o, Rng& rng) {
  o.length = uniform(rng, 1150, 1250);
  o.width = 255;
  o.height = 320;
  const double l = o.length, w = o.width;
  const cv::Vec3f body =
      pick_colour(rng, {{0.70f, 0.72f, 0.72f}, {0.05f, 0.55f, 0.75f}, {0.55f, 0.25f, 0.05f}});
  o.parts.push_back(patch(band(l, w, -0.5, 0.5, 1.0), body));
  o.parts.push_back(patch(band(l, w, 0.42, 0.5, 0.9), kGlass));
  o.parts.push_back(patch(band(l, w, -0.2, 0.1, 0.5), {0.35f, 0.36f, 0.37f}));
  o.parts.push_back(patch(band(l, w, -0.42, -0.3, 0.4), {0.25f, 0.26f, 0.27f}));
  add_vehicle_lights(o, true);
}

void build_truck(SceneObject& o, Rng& rng, bool tractor) {
  o.length = tractor ? uniform(rng, 600, 650) : uniform(rng, 820, 950);
  o.width = 250;
  o.height = 380;
  const double l = o.length, w = o.width;
  const double cab = 230.0 / l;
  const cv::Vec3f cab_colour = pick_colour(rng, kCarColours);
  o.parts.push_back(patch(band(l, w, -0.5, 0.5, 0.9), {0.06f, 0.06f, 0.06f}));
  o.parts.push_back(patch(band(l, w, 0.5 - cab, 0.5, 1.0), cab_colour));
  o.parts.push_back(patch(band(l, w, 0.5 - cab * 0.35, 0.5 - cab * 0.15, 0.8), kGlass));
  if (!tractor) {
    o.parts.push_back(patch(band(l, w, -0.5, 0.5 - cab - 0.02, 1.0), {0.68f, 0.69f, 0.70f}));
  }
  add_vehicle_lights(o, !tractor);
}

void build_trailer(SceneObject& o, Rng& rng) {
  o.length = uniform(rng, 1300, 1380);
  o.width = 255;
  o.height = 380;
  const cv::Vec3f box =
      pick_colour(rng, {{0.70f, 0.70f, 0.70f}, {0.15f, 0.20f, 0.55f}, {0.50f, 0.30f, 0.10f}});
  o.parts.push_back(patch(band(o.length, o.width, -0.5, 0.5, 1.0), box));
  o.parts.push_back(patch(band(o.length, o.width, -0.45, 0.45, 0.15), box * 0.85f));
  o.lights.push_back(
      patch(rect(-0.5 * o.length, 0.3 * o.width, -0.49 * o.length, 0.46 * o.width), kTaillight));
  o.lights.push_back(
      patch(rect(-0.5 * o.length, -0.46 * o.width, -0.49 * o.length, -0.3 * o.width), kTaillight));
  o.has_lights = true;
}

void build_rider(SceneObject& o, Rng& rng, double torso_x) {
  o.parts.push_back(patch(ellipse(torso_x, 0, 22, 24, 12), pick_colour(rng, kClothes)));
  o.parts.push_back(patch(ellipse(torso_x + 4, 0, 12, 11, 10),
                          pick_colour(rng, {{0.05f, 0.05f, 0.06f}, {0.6f, 0.6f, 0.6f}})));
}

void build_two_wheeler(SceneObject& o, Rng& rng, bool motor) {
  o.length = motor ? uniform(rng, 200, 225) : uniform(rng, 170, 185);
  o.width = motor ? 80 : 60;
  o.height = motor ? 150 : 175;
  const double l = o.length;
  const cv::Vec3f frame = motor ? pick_colour(rng, kCarColours) : cv::Vec3f{0.1f, 0.1f, 0.1f};
  o.parts.push_back(patch(rect(-0.5 * l, -(motor ? 18 : 5), 0.5 * l, motor ? 18 : 5), frame));
  o.parts.push_back(patch(rect(0.3 * l, -o.width / 2, 0.3 * l + 8, o.width / 2), frame * 0.6f));
  build_rider(o, rng, -0.05 * l);
  o.lights.push_back(patch(ellipse(0.48 * l, 0, 6, 6, 8), kHeadlight * (motor ? 1.f : 0.5f)));
  o.has_lights = true;
}

void build_pedestrian(SceneObject& o, Rng& rng) {
  o.length = uniform(rng, 38, 48);
  o.width = uniform(rng, 50, 60);
  o.height = uniform(rng, 160, 190);
  o.parts.push_back(
      patch(ellipse(0, 0, o.length / 2, o.width / 2, 12), pick_colour(rng, kClothes)));
  o.parts.push_back(patch(ellipse(1, 0, 11, 10, 10),
                          pick_colour(rng, {{0.04f, 0.05f, 0.07f}, {0.10f, 0.22f, 0.35f}})));
}

void build(SceneObject& o, Rng& rng) {
  switch (o.cls) {
    case ObjectClass::kPedestrian:
      build_pedestrian(o, rng);
      break;
    case ObjectClass::kBicycle:
      build_two_wheeler(o, rng, false);
      break;
    case ObjectClass::kMotorcycle:
      build_two_wheeler(o, rng, true);
      break;
    case ObjectClass::kCar:
      build_car(o, rng);
      break;
    case ObjectClass::kBus:
      build_bus(o, rng);
      break;
    case ObjectClass::kTruck:
      build_truck(o, rng, false);
      break;
    case ObjectClass::kTrailer:
      build_trailer(o, rng);
      break;
  }
}

ObjectClass pick_class(Rng& rng) {
  // car 44 %, pedestrian 18 %, bicycle 12 %, motorcycle 8 %, truck 10 %, bus 8 %.
  const double u = uniform(rng, 0, 1);
  if (u < 0.44) return ObjectClass::kCar;
  if (u < 0.62) return ObjectClass::kPedestrian;
  if (u < 0.74) return ObjectClass::kBicycle;
  if (u < 0.82) return ObjectClass::kMotorcycle;
  if (u < 0.92) return ObjectClass::kTruck;
  return ObjectClass::kBus;
}

double cruise_speed(ObjectClass c, Rng& rng) {
  switch (c) {
    case ObjectClass::kPedestrian:
      return uniform(rng, 110, 160);
    case ObjectClass::kBicycle:
      return uniform(rng, 350, 600);
    case ObjectClass::kMotorcycle:
      return uniform(rng, 800, 1300);
    case ObjectClass::kCar:
      return uniform(rng, 700, 1300);
    default:
      return uniform(rng, 600, 1000);
  }
}

/// A lane for a vehicle: (lateral position, heading) along a vertical or horizontal road.
struct Lane {
  cv::Point2d point;  ///< A point on the lane centre line.
  double heading;
};

Lane vehicle_lane(Rng& rng, bool vertical, int direction, bool two_wheeler) {
  const double side = two_wheeler ? 720 : (pick(rng, 2) == 0 ? 175 : 525);
  if (vertical) {
    // Southbound (+y) keeps to the west (x < 0), northbound to the east.
    return direction > 0 ? Lane{{-side, 0}, kPi / 2} : Lane{{side, 0}, -kPi / 2};
  }
  return direction > 0 ? Lane{{0, side}, 0.0} : Lane{{0, -side}, kPi};
}

Lane pedestrian_lane(Rng& rng, int direction) {
  const double offset = uniform(rng, -80, 80);
  const double side = pick(rng, 2) == 0 ? 1 : -1;
  switch (pick(rng, 3)) {
    case 0:  // sidewalk along the vertical road
      return {{side * 1000 + offset, 0}, direction > 0 ? kPi / 2 : -kPi / 2};
    case 1:  // sidewalk along the horizontal road
      return {{0, side * 1000 + offset}, direction > 0 ? 0.0 : kPi};
    default:  // on a crosswalk, across the vertical road
      return {{0, side * 1050 + offset}, direction > 0 ? 0.0 : kPi};
  }
}

cv::Point2d unit(double heading) { return {std::cos(heading), std::sin(heading)}; }

/// Places a cruising object so that at a random time t_c in the run it is at a random point of
/// the visible stretch of its lane.
void place_cruising(SceneObject& o, const Lane& lane, Rng& rng, double duration) {
  const double t_c = uniform(rng, 0.1, 0.9) * duration;
  const double along = uniform(rng, -1700, 1700);
  const cv::Point2d d = unit(lane.heading);
  o.motion.heading = lane.heading;
  o.motion.speed = cruise_speed(o.cls, rng);
  o.motion.origin = lane.point + d * (along - o.motion.speed * t_c);
}

/// Stops a vehicle just before the stop line of its lane (front 60 cm before it).
cv::Point2d stop_position(const Lane& lane, double length) {
  const cv::Point2d d = unit(lane.heading);
  const double back = 1250 + 60 + length / 2;
  if (std::abs(d.x) > 0.5) return {-d.x * back, lane.point.y};
  return {lane.point.x, -d.y * back};
}

void add_ground(Scene& s) {
  auto& g = s.ground;
  const cv::Vec3f asphalt{0.17f, 0.17f, 0.18f};
  const cv::Vec3f white{0.80f, 0.80f, 0.80f};
  const cv::Vec3f yellow{0.10f, 0.55f, 0.70f};
  const double far = 9000;
  g.push_back(patch(rect(-far, -far, far, far), {0.10f, 0.28f, 0.16f}));
  // Roofs: north-east and south-west blocks.
  for (double sx : {1.0, -1.0}) {
    const double sy = -sx;
    g.push_back(patch(rect(sx * 1400, sy * 1400, sx * 2700, sy * 2600), {0.30f, 0.32f, 0.36f}));
    g.push_back(patch(rect(sx * 2900, sy * 1400, sx * 4200, sy * 3000), {0.12f, 0.18f, 0.45f}));
    g.push_back(patch(rect(sx * 1700, sy * 1700, sx * 2000, sy * 1900), {0.55f, 0.56f, 0.56f}));
    g.push_back(patch(rect(sx * 2200, sy * 2000, sx * 2450, sy * 2350), {0.08f, 0.08f, 0.09f}));
    g.push_back(patch(rect(sx * 3200, sy * 1800, sx * 3600, sy * 2100), {0.45f, 0.45f, 0.47f}));
  }
  // Parking lots: south-east and north-west.
  for (double s1 : {1.0, -1.0}) {
    g.push_back(patch(rect(s1 * 1300, s1 * 1300, s1 * 3500, s1 * 2000), asphalt * 1.15f));
    for (int k = 0; k <= 7; ++k) {
      const double x = s1 * (1400 + 270 * k);
      g.push_back(patch(rect(x - 6, s1 * 1330, x + 6, s1 * 1860), white * 0.9f));
    }
  }
  // Sidewalks, then the roads over them.
  const cv::Vec3f concrete{0.42f, 0.43f, 0.45f};
  g.push_back(patch(rect(-1200, -far, 1200, far), concrete));
  g.push_back(patch(rect(-far, -1200, far, 1200), concrete));
  g.push_back(patch(rect(-800, -far, 800, far), asphalt));
  g.push_back(patch(rect(-far, -800, far, 800), asphalt));
  for (double sgn : {1.0, -1.0}) {
    // Dashed lane lines and edge lines on the four arms.
    for (double y = 1300; y < far; y += 750) {
      for (double x : {350.0, -350.0}) {
        g.push_back(patch(rect(x - 7, sgn * y, x + 7, sgn * (y + 300)), white));
        g.push_back(patch(rect(sgn * y, x - 7, sgn * (y + 300), x + 7), white));
      }
    }
    g.push_back(patch(rect(sgn * 1250, -7, sgn * far, 7), white));
    for (double x : {778.0, -778.0}) {
      g.push_back(patch(rect(x - 7, sgn * 1250, x + 7, sgn * far), white));
      g.push_back(patch(rect(sgn * 1250, x - 7, sgn * far, x + 7), white));
    }
    for (double c : {18.0, -18.0}) {
      g.push_back(patch(rect(c - 6, sgn * 1250, c + 6, sgn * far), yellow));
    }
    // Stop lines (right-hand traffic) and crosswalks.
    g.push_back(patch(rect(-sgn * 790, -sgn * 1290, -sgn * 10, -sgn * 1250), white));
    g.push_back(patch(rect(-sgn * 1290, sgn * 10, -sgn * 1250, sgn * 790), white));
    for (double x = -760; x < 770; x += 100) {
      g.push_back(patch(rect(x, sgn * 900, x + 50, sgn * 1200), white));
      g.push_back(patch(rect(sgn * 900, x, sgn * 1200, x + 50), white));
    }
  }
  // Street furniture: lamp posts, benches, bins, a bus shelter, flag poles.
  for (const auto& l : s.street_lights) {
    g.push_back(patch(ellipse(l.position.x, l.position.y, 18, 18, 10), {0.08f, 0.08f, 0.08f}));
  }
  g.push_back(patch(rect(1050, -2700, 1180, -2250), {0.55f, 0.60f, 0.60f}));
  for (double y : {-1600.0, 1700.0, 3000.0}) {
    g.push_back(patch(rect(1120, y, 1170, y + 180), {0.10f, 0.20f, 0.35f}));
    g.push_back(patch(ellipse(-1130, y + 300, 28, 28, 10), {0.05f, 0.20f, 0.08f}));
  }
  for (double x : {-1600.0, 2300.0}) {
    g.push_back(patch(rect(x, 1120, x + 180, 1170), {0.10f, 0.20f, 0.35f}));
  }
  for (const auto& w : s.wigglers) {
    if (w.flag) g.push_back(patch(ellipse(w.centre.x, w.centre.y, 8, 8, 8), {0.6f, 0.6f, 0.6f}));
  }
}

void add_street_lights(Scene& s) {
  for (double a : {-3400.0, -2000.0, 2000.0, 3400.0}) {
    for (double b : {-900.0, 900.0}) {
      s.street_lights.push_back({{b, a}});
      s.street_lights.push_back({{a, b}});
    }
  }
  for (double x : {-900.0, 900.0}) {
    for (double y : {-900.0, 900.0}) s.street_lights.push_back({{x, y}});
  }
}

void add_wigglers(Scene& s, Rng& rng) {
  const std::vector<cv::Point2d> trees = {
      {1080, -1800}, {1080, -3100},  {-1080, 1800},  {-1080, 3100},  {1800, 1080},
      {3100, 1080},  {-1800, -1080}, {-3100, -1080}, {-1080, -1900}, {1080, 2000},
      {2000, -1080}, {-2000, 1080},  {-2300, 1700},  {2600, -2700},  {-3000, 2500}};
  for (const auto& c : trees) {
    Wiggler w;
    w.centre = c;
    w.radius = uniform(rng, 220, 330);
    w.freq = uniform(rng, 0.4, 1.2);
    w.phase = uniform(rng, 0, 2 * kPi);
    w.bgr = {0.05f, 0.20f, 0.08f};
    w.bgr_inner = {0.09f, 0.32f, 0.14f};
    for (int k = 0; k < 16; ++k) w.vertex_phase.push_back(uniform(rng, 0, 2 * kPi));
    s.wigglers.push_back(w);
  }
  const std::vector<cv::Vec3f> flags = {
      {0.1f, 0.1f, 0.7f}, {0.6f, 0.3f, 0.05f}, {0.1f, 0.6f, 0.7f}};
  for (int k = 0; k < 3; ++k) {
    Wiggler w;
    w.flag = true;
    w.centre = {1500.0 + 250 * k, -1330};
    w.radius = 130;
    w.freq = uniform(rng, 1.0, 1.6);
    w.phase = uniform(rng, -0.3, 0.3);
    w.bgr = flags[static_cast<std::size_t>(k)];
    s.wigglers.push_back(w);
  }
}

SceneObject make_object(int id, ObjectClass cls, Rng& rng) {
  SceneObject o;
  o.id = id;
  o.cls = cls;
  build(o, rng);
  return o;
}

void add_moving(Scene& s, Rng& rng, int& id) {
  const double duration = s.params.duration_s;
  for (int n = 0; n < s.params.moving_objects; ++n) {
    const ObjectClass cls = pick_class(rng);
    const bool with_trailer = cls == ObjectClass::kTruck && pick(rng, 2) == 0;
    SceneObject o;
    o.id = id++;
    o.cls = cls;
    if (with_trailer) {
      build_truck(o, rng, true);
    } else {
      build(o, rng);
    }
    const int direction = pick(rng, 2) == 0 ? 1 : -1;
    const bool vertical = pick(rng, 2) == 0;
    if (cls == ObjectClass::kPedestrian) {
      place_cruising(o, pedestrian_lane(rng, direction), rng, duration);
      s.objects.push_back(o);
      continue;
    }
    const bool two_wheeler = cls == ObjectClass::kBicycle || cls == ObjectClass::kMotorcycle;
    const Lane lane = vehicle_lane(rng, vertical, direction, cls == ObjectClass::kBicycle);
    if (!two_wheeler && uniform(rng, 0, 1) < 0.2) {
      o.motion.origin = stop_position(lane, o.length);
      o.motion.heading = lane.heading;
      o.motion.speed = cruise_speed(cls, rng);
      o.motion.start_s = uniform(rng, 0.2, 0.6) * duration;
      o.motion.accel = cls == ObjectClass::kCar ? 250 : 150;
    } else {
      place_cruising(o, lane, rng, duration);
    }
    s.objects.push_back(o);
    if (with_trailer) {
      SceneObject t = make_object(id++, ObjectClass::kTrailer, rng);
      t.motion = o.motion;
      t.motion.offset_back = o.length / 2 + 60 + t.length / 2;
      s.objects.push_back(t);
    }
  }
}

void add_standing(Scene& s, Rng& rng, int& id) {
  for (int n = 0; n < s.params.standing_objects; ++n) {
    const bool person = n % 2 == 1;
    SceneObject o = make_object(id++, person ? ObjectClass::kPedestrian : ObjectClass::kCar, rng);
    if (person) {
      o.motion.origin = {uniform(rng, 860, 1150) * (pick(rng, 2) ? 1 : -1),
                         uniform(rng, 860, 1150) * (pick(rng, 2) ? 1 : -1)};
      o.motion.heading = uniform(rng, -kPi, kPi);
    } else {
      // Waiting at the westbound stop line.
      const Lane lane{{0, n % 4 == 0 ? -175.0 : -525.0}, kPi};
      o.motion.origin = stop_position(lane, o.length);
      o.motion.heading = lane.heading;
    }
    o.motion.start_s = 1e9;
    s.objects.push_back(o);
  }
}

void add_parked(Scene& s, Rng& rng, int& id) {
  std::vector<int> bays(14);
  for (int k = 0; k < 14; ++k) bays[static_cast<std::size_t>(k)] = k;
  std::shuffle(bays.begin(), bays.end(), rng);
  for (int n = 0; n < s.params.parked_vehicles; ++n) {
    const int bay = bays[static_cast<std::size_t>(n)];
    const double sgn = bay < 7 ? 1 : -1;
    SceneObject o = make_object(id++, ObjectClass::kCar, rng);
    o.parked = true;
    o.motion.origin = {sgn * (1400 + 270 * (bay % 7) + 135), sgn * 1600};
    o.motion.heading = pick(rng, 2) == 0 ? kPi / 2 : -kPi / 2;
    o.motion.start_s = 1e9;
    s.objects.push_back(o);
  }
}

void set_lighting(Scene& s) {
  switch (s.params.illumination) {
    case Illumination::kDay:
      s.ambient = 1;
      break;
    case Illumination::kNightLit:
      s.ambient = 0.03;
      s.flicker_depth = 0.12;
      s.street_lights_on = true;
      s.beam_near = 0.2;
      s.beam_far = 0.07;
      s.lights_on = true;
      break;
    case Illumination::kNightDark:
      s.ambient = 0.02;
      s.beam_near = 0.3;
      s.beam_far = 0.1;
      s.lights_on = true;
      break;
  }
}

}  // namespace

std::string_view class_name(ObjectClass c) {
  switch (c) {
    case ObjectClass::kPedestrian:
      return "PEDESTRIAN";
    case ObjectClass::kBicycle:
      return "BICYCLE";
    case ObjectClass::kCar:
      return "CAR";
    case ObjectClass::kMotorcycle:
      return "MOTORCYCLE";
    case ObjectClass::kBus:
      return "BUS";
    case ObjectClass::kTruck:
      return "TRUCK";
    case ObjectClass::kTrailer:
      return "TRAILER";
  }
  return "UNKNOWN";
}

std::string_view to_string(Illumination i) {
  switch (i) {
    case Illumination::kDay:
      return "day";
    case Illumination::kNightLit:
      return "night-lit";
    case Illumination::kNightDark:
      return "night-dark";
  }
  return "day";
}

bool parse_illumination(std::string_view text, Illumination& out) {
  for (Illumination i : {Illumination::kDay, Illumination::kNightLit, Illumination::kNightDark}) {
    if (text == to_string(i)) {
      out = i;
      return true;
    }
  }
  return false;
}

double Motion::distance(double t) const {
  if (start_s < 0) return speed * t - offset_back;
  if (t <= start_s || accel <= 0) return -offset_back;
  const double tau = t - start_s;
  const double t_acc = speed / accel;
  if (tau < t_acc) return 0.5 * accel * tau * tau - offset_back;
  return 0.5 * accel * t_acc * t_acc + speed * (tau - t_acc) - offset_back;
}

double Motion::speed_at(double t) const {
  if (start_s < 0) return speed;
  if (t <= start_s || accel <= 0) return 0;
  return std::min(speed, accel * (t - start_s));
}

Pose SceneObject::pose(double t) const {
  const cv::Point2d d = unit(motion.heading);
  return {motion.origin + d * motion.distance(t), motion.heading};
}

std::vector<cv::Point2d> SceneObject::to_world(const std::vector<cv::Point2d>& local,
                                               double t) const {
  const Pose p = pose(t);
  const double c = std::cos(p.heading);
  const double s = std::sin(p.heading);
  std::vector<cv::Point2d> out;
  out.reserve(local.size());
  for (const auto& q : local) {
    out.push_back({p.position.x + c * q.x - s * q.y, p.position.y + s * q.x + c * q.y});
  }
  return out;
}

std::vector<cv::Point2d> SceneObject::footprint(double t) const {
  return to_world(rect(-length / 2, -width / 2, length / 2, width / 2), t);
}

bool SceneObject::moving_at(double t) const { return motion.speed_at(t) >= kMovingSpeed; }

std::vector<std::vector<cv::Point2d>> Wiggler::polygons(double t, bool wiggle) const {
  const double w = wiggle ? 1.0 : 0.0;
  if (flag) {
    const double a = phase + w * (0.35 * std::sin(2 * kPi * freq * t) +
                                  0.12 * std::sin(2 * kPi * 2.3 * freq * t + 1));
    const cv::Point2d d{std::cos(a), std::sin(a)};
    const cv::Point2d n{-d.y * radius * 0.3, d.x * radius * 0.3};
    const cv::Point2d tip = centre + d * radius;
    return {{centre + n, centre - n, tip - n * 0.8, tip + n * 0.8}};
  }
  const cv::Point2d shift{w * 7 * std::sin(2 * kPi * 0.8 * freq * t + phase),
                          w * 5 * std::cos(2 * kPi * 0.7 * freq * t + phase)};
  std::vector<cv::Point2d> outer, inner;
  const int n = static_cast<int>(vertex_phase.size());
  for (int k = 0; k < n; ++k) {
    const double ph = vertex_phase[static_cast<std::size_t>(k)];
    const double r =
        radius * (1 + 0.05 * std::cos(ph)) * (1 + w * 0.03 * std::sin(2 * kPi * freq * t + ph));
    const double a = 2 * kPi * k / n;
    const cv::Point2d dir{std::cos(a), std::sin(a)};
    outer.push_back(centre + shift + dir * r);
    inner.push_back(centre + shift * 1.6 + cv::Point2d{-0.2 * radius, -0.15 * radius} +
                    dir * (0.55 * r));
  }
  return {outer, inner};
}

config::Issues SceneParams::validate() const {
  config::Issues issues;
  if (!(duration_s > 0 && duration_s <= 3600))
    issues.push_back({"seconds", "expected a duration in (0, 3600] s"});
  if (moving_objects < 0 || moving_objects > 200)
    issues.push_back({"objects", "expected 0 to 200 moving objects"});
  if (standing_objects < 0 || standing_objects > 20)
    issues.push_back({"standing", "expected 0 to 20 standing objects"});
  if (parked_vehicles < 0 || parked_vehicles > 14)
    issues.push_back({"parked", "expected 0 to 14 parked vehicles (the parking bays)"});
  return issues;
}

Scene Scene::generate(const SceneParams& params) {
  Scene s;
  s.params = params;
  Rng rng(params.seed * 0x9E3779B97F4A7C15ULL + 0x5CE11E);
  add_street_lights(s);
  set_lighting(s);
  add_wigglers(s, rng);
  add_ground(s);
  int id = 0;
  add_moving(s, rng, id);
  add_standing(s, rng, id);
  add_parked(s, rng, id);
  std::stable_sort(s.objects.begin(), s.objects.end(),
                   [](const auto& a, const auto& b) { return a.height < b.height; });
  return s;
}

double Scene::flicker(double t) const { return 1 + flicker_depth * std::cos(2 * kPi * 100 * t); }

}  // namespace evfuse::sim
