#pragma once
/// @file
/// @brief The simulated intersection seen from high above: static ground (roads, lane markings,
/// sidewalks, crossings, roofs, a parking lot, street furniture), parked vehicles, moving and
/// standing traffic of the paper's seven classes, trees and flags that wiggle, street lights.
///
/// World: the ground plane in centimetres, x east, y south, origin at the centre of the
/// intersection. Right-hand traffic: southbound lanes at x = -175 / -525, northbound at +175 /
/// +525, eastbound at y = +175 / +525, westbound at -175 / -525. Every shape is a convex polygon
/// in the world, so a camera homography maps it exactly onto a convex polygon in the image.

#include <cstdint>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/config/issues.hpp"

namespace evfuse::sim {

/// @brief The paper's seven traffic classes.
enum class ObjectClass : std::uint8_t {
  kPedestrian,
  kBicycle,
  kCar,
  kMotorcycle,
  kBus,
  kTruck,
  kTrailer
};
/// @brief TUMTraf class name: "PEDESTRIAN", "BICYCLE", "CAR", "MOTORCYCLE", "BUS", "TRUCK",
/// "TRAILER".
std::string_view class_name(ObjectClass c);

/// @brief Lighting scenario (the paper's test split).
enum class Illumination : std::uint8_t { kDay, kNightLit, kNightDark };
/// @brief "day", "night-lit", "night-dark".
std::string_view to_string(Illumination i);
/// @brief Inverse of to_string(); false for an unknown name.
bool parse_illumination(std::string_view text, Illumination& out);

/// @brief A convex polygon with a colour (linear reflectance, BGR, and its grey value).
struct Patch {
  std::vector<cv::Point2d> poly;  ///< World cm (static) or object-local cm (x forward, y left).
  cv::Vec3f bgr;                  ///< Reflectance (albedo) or, for lights, radiance.
  float grey = 0;                 ///< 0.114 B + 0.587 G + 0.299 R (what the event camera sees).
};

/// @brief Where an object is at a time.
struct Pose {
  cv::Point2d position;  ///< World cm.
  double heading = 0;    ///< Radians; 0 = east (+x), pi/2 = south (+y).
};

/// @brief Straight-line motion along a lane: constant speed, or stopped until `start_s` then
/// accelerating to `speed` (traffic-light start), or standing still (speed 0).
struct Motion {
  cv::Point2d origin;      ///< Position at t = 0 (constant speed) or while stopped.
  double heading = 0;      ///< Direction of travel, radians.
  double speed = 0;        ///< Cruise speed, cm/s.
  double start_s = -1;     ///< < 0: cruising from the start; else stopped until this time.
  double accel = 0;        ///< cm/s^2 after start_s.
  double offset_back = 0;  ///< cm behind the leading vehicle (trailers follow their truck).

  /// @brief Distance travelled since t = 0, cm (negative before 0 for cruising objects).
  double distance(double t) const;
  /// @brief Speed at t, cm/s.
  double speed_at(double t) const;
};

/// @brief One traffic object or parked vehicle.
struct SceneObject {
  int id = 0;
  ObjectClass cls = ObjectClass::kCar;
  double length = 0;  ///< cm, along the heading.
  double width = 0;   ///< cm.
  double height = 0;  ///< cm (shadow length, drawing order: taller objects are drawn later).
  bool parked = false;
  bool has_lights = false;    ///< Headlights / tail lights (and beams at night).
  std::vector<Patch> parts;   ///< Local polygons, drawn in order (body first).
  std::vector<Patch> lights;  ///< Local emissive polygons (radiance; only at night).
  Motion motion;

  /// @brief Pose at t seconds.
  Pose pose(double t) const;
  /// @brief Transforms a local polygon to the world at t.
  std::vector<cv::Point2d> to_world(const std::vector<cv::Point2d>& local, double t) const;
  /// @brief The footprint (length x width rectangle) in the world at t.
  std::vector<cv::Point2d> footprint(double t) const;
  /// @brief True when the object moves at t (speed >= kMovingSpeed).
  bool moving_at(double t) const;
};

/// @brief Objects slower than this (cm/s) count as standing in the labels.
inline constexpr double kMovingSpeed = 30.0;

/// @brief A tree canopy (wiggles in the wind) or a flag (flutters).
struct Wiggler {
  cv::Point2d centre;  ///< Canopy centre or flag pole, world cm.
  double radius = 0;   ///< Canopy radius or flag length, cm.
  double freq = 1;     ///< Hz.
  double phase = 0;
  bool flag = false;
  cv::Vec3f bgr, bgr_inner;
  std::vector<double> vertex_phase;  ///< Per-vertex phases of the canopy outline.

  /// @brief Polygons at time t in the world (canopy: outer + inner highlight; flag: one quad).
  std::vector<std::vector<cv::Point2d>> polygons(double t, bool wiggle) const;
};

/// @brief A street light: a Gaussian pool of light on the ground and an emissive lamp head.
struct StreetLight {
  cv::Point2d position;
  double sigma = 500;   ///< cm.
  double power = 0.45;  ///< Illumination at the centre (day sun = 1).
};

/// @brief What to generate.
struct SceneParams {
  Illumination illumination = Illumination::kDay;
  double duration_s = 4;     ///< Objects are placed so that they cross the view within it.
  int moving_objects = 12;   ///< Moving traffic (a truck's trailer counts as one more).
  int standing_objects = 2;  ///< Traffic standing still the whole time (waiting car, pedestrian).
  int parked_vehicles = 6;   ///< In the parking lot.
  bool shadows = true;       ///< Day: objects cast shadows that move with them.
  bool wiggle = true;        ///< Trees and flags move (background motion that is not traffic).
  std::uint64_t seed = 1;

  /// @brief duration_s in (0, 3600], counts in [0, 200].
  config::Issues validate() const;
};

/// @brief A generated scene; everything is a pure function of SceneParams.
struct Scene {
  SceneParams params;
  std::vector<Patch> ground;         ///< Static ground and furniture, painted in order.
  std::vector<SceneObject> objects;  ///< Sorted by drawing order (height, then id).
  std::vector<Wiggler> wigglers;
  std::vector<StreetLight> street_lights;  ///< Posts in every scene; lit only in night-lit.
  bool street_lights_on = false;
  cv::Point2d shadow_per_cm{0.30, 0.18};  ///< Ground offset of a shadow per cm of height.
  double ambient = 1;                     ///< Uniform illumination (sun + sky by day).
  double flicker_depth = 0;               ///< Street lights: power * (1 + depth * cos(2 pi 100 t)).
  double beam_near = 0;                   ///< Headlight beams on the ground (0 = lights off, day).
  double beam_far = 0;
  bool lights_on = false;  ///< Vehicle lights emit (night scenes).

  /// @brief Builds the scene for `params` (must validate).
  static Scene generate(const SceneParams& params);
  /// @brief Street-light factor at t: 1 + flicker_depth * cos(2 pi 100 t) (mains 50 Hz).
  double flicker(double t) const;
};

}  // namespace evfuse::sim
