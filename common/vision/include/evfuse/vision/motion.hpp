#pragma once
/// @file
/// @brief Motion masks on RGB frames: two- and three-frame differencing, KNN background
/// refinement, camera-motion rejection (Shi-Tomasi + pyramidal Lucas-Kanade), and a pipeline
/// that chains them: stabilise -> difference -> refine.
///
/// Conventions shared by every class here:
/// - Input frames are CV_8UC1 (grey) or CV_8UC3 (BGR, converted with cv::COLOR_BGR2GRAY).
/// - Masks are CV_8UC1, 255 = moving, 0 = static, the size of the input frame.
/// - Output matrices are (re)allocated only when the frame size changes, so a caller that keeps
///   passing the same cv::Mat gets no per-frame allocation.

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "evfuse/config/issues.hpp"

namespace cv {
class BackgroundSubtractorKNN;
}

namespace evfuse::vision {

/// @brief Converts `frame` (CV_8UC1 or CV_8UC3 BGR, cv::COLOR_BGR2GRAY) to grey into `gray`,
/// which never shares `frame`'s pixels. Throws std::invalid_argument on other types.
void to_gray(const cv::Mat& frame, cv::Mat& gray);

/// @brief Settings shared by the two- and three-frame differences; keys under `prefix`.
struct DifferenceParams {
  int threshold = 25;    ///< T: a pixel moves where |I_a - I_b| > T (grey levels, 0..254).
  int blur_kernel = 0;   ///< Box blur of each grey frame before differencing: 0 or 1 = off,
                         ///< else an odd size in [3, 31].
  int open_kernel = 0;   ///< Morphological opening (removes specks) of the mask: 0 or 1 = off,
                         ///< else an odd elliptical kernel size in [3, 31].
  int close_kernel = 0;  ///< Morphological closing (fills gaps), after the opening; as above.

  /// @brief Range checks; issue keys are `prefix` + ".threshold" etc.
  config::Issues validate(const std::string& prefix) const;
};

/// @brief to_gray() then DifferenceParams' blur: the frame as the differences see it. `out`
/// never shares `frame`'s pixels; `scratch` is a reusable work buffer.
void prefilter(const DifferenceParams& params, const cv::Mat& frame, cv::Mat& out,
               cv::Mat& scratch);
/// @brief Applies DifferenceParams' opening then closing to `mask` in place.
void clean_mask(const DifferenceParams& params, cv::Mat& mask);

/// @brief Two-frame difference, used by fusion: mask_t = |I_t - I_{t-1}| > T, then clean-up.
///
/// Exact definition: with g = prefilter(grey(frame)), mask(x) = 255 iff |g_t(x) - g_{t-1}(x)| > T
/// (integer grey levels), followed by the optional opening and closing. The first frame after
/// construction or reset() has no predecessor; its mask is all zero and process() returns false.
class TwoFrameMotion {
 public:
  using Params = DifferenceParams;  ///< Keys are reported under "two_frame.".

  /// @brief Builds the detector; `params` must validate (throws std::invalid_argument).
  explicit TwoFrameMotion(const Params& params);

  /// @brief Stateless core: `mask` = clean(|current - previous| > T) of two prefiltered grey
  /// frames of equal size.
  void difference(const cv::Mat& previous, const cv::Mat& current, cv::Mat& mask) const;
  /// @brief Feeds the next frame; returns true when `mask` holds a real mask (not the first frame).
  bool process(const cv::Mat& frame, cv::Mat& mask);
  /// @brief Forgets the previous frame.
  void reset();
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  Params params_;
  bool have_previous_ = false;
  cv::Mat scratch_;
  cv::Mat current_;
  cv::Mat previous_;
};

/// @brief Three-frame difference, used by calibration:
/// M_t = (|I_t - I_{t-1}| > T) AND (|I_{t-1} - I_{t-2}| > T), then clean-up.
///
/// Only pixels that moved in both consecutive intervals survive, which removes the "ghost" a
/// two-frame difference leaves where an object was. The opening/closing is applied to the AND,
/// not to the two binary differences. The first two frames give an all-zero mask (returns false).
class ThreeFrameMotion {
 public:
  using Params = DifferenceParams;  ///< Keys are reported under "three_frame.".

  /// @brief Builds the detector; `params` must validate (throws std::invalid_argument).
  explicit ThreeFrameMotion(const Params& params);

  /// @brief Stateless core on three prefiltered grey frames (oldest first).
  void difference(const cv::Mat& i_t2, const cv::Mat& i_t1, const cv::Mat& i_t,
                  cv::Mat& mask) const;
  /// @brief Combines two raw binary differences (|I_t - I_{t-1}| > T and |I_{t-1} - I_{t-2}| > T)
  /// into the cleaned mask; lets a caller reuse the previous step's binary difference.
  void combine(const cv::Mat& binary_t, const cv::Mat& binary_t1, cv::Mat& mask) const;
  /// @brief Feeds the next frame; returns true from the third frame on. Costs one difference per
  /// frame (the previous binary difference is kept).
  bool process(const cv::Mat& frame, cv::Mat& mask);
  /// @brief Forgets the history.
  void reset();
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  Params params_;
  int frames_ = 0;
  cv::Mat scratch_;
  cv::Mat current_;
  cv::Mat previous_;
  cv::Mat binary_;       // |I_t - I_{t-1}| > T
  cv::Mat binary_prev_;  // |I_{t-1} - I_{t-2}| > T
};

/// @brief Raw binary difference without clean-up: out = 255 where |a - b| > threshold.
void binary_difference(const cv::Mat& a, const cv::Mat& b, int threshold, cv::Mat& out);

/// @brief Refines a motion mask with OpenCV's KNN background subtractor: refined = mask AND
/// foreground(frame). The background model learns from every frame passed to process().
class KnnRefinement {
 public:
  /// @brief Configuration; keys are reported under "knn.".
  struct Params {
    int history = 500;              ///< Frames the background model remembers.
    double dist2_threshold = 400.;  ///< Squared distance to the nearest sample for "background".
    bool detect_shadows = false;    ///< Paper: false (shadows would be a third label, 127).
    double learning_rate = -1.;     ///< -1 = automatic (1 / min(frames, history)), else [0, 1].
    double scale = 1.0;  ///< The model runs on the frame resized by this factor (0, 1]; the
                         ///< foreground is scaled back with nearest-neighbour interpolation.

    /// @brief Range checks: history >= 1, dist2_threshold > 0, learning_rate -1 or in [0, 1],
    /// scale in (0, 1].
    config::Issues validate() const;
  };

  /// @brief Builds the refinement; `params` must validate (throws std::invalid_argument).
  explicit KnnRefinement(const Params& params);
  ~KnnRefinement();
  KnnRefinement(KnnRefinement&&) noexcept;
  KnnRefinement& operator=(KnnRefinement&&) noexcept;

  /// @brief Updates the model with `frame` (grey or BGR) and writes its foreground (0/255).
  void update(const cv::Mat& frame, cv::Mat& foreground);
  /// @brief Updates the model with `frame`; `refined` = `mask` AND foreground.
  void process(const cv::Mat& frame, const cv::Mat& mask, cv::Mat& refined);
  /// @brief The last foreground (0/255, frame-sized).
  const cv::Mat& foreground() const noexcept { return foreground_; }
  /// @brief Restarts the background model.
  void reset();
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  Params params_;
  cv::Ptr<cv::BackgroundSubtractorKNN> model_;
  cv::Mat small_;
  cv::Mat small_fg_;
  cv::Mat foreground_;
};

/// @brief How a flow vector is classified as camera motion or object motion.
enum class FlowRule : std::uint8_t {
  kLength,    ///< Paper: camera motion iff |v| < median(|v|) + C.
  kResidual,  ///< Camera motion iff |v - m| < median(|v - m|) + C, m = component-wise median
              ///< vector. Same as kLength for a still camera (m ~ 0); unlike kLength it does
              ///< not take an object moving against a camera shake for camera motion.
};

/// @brief The model fitted to the camera-motion vectors.
enum class GlobalModel : std::uint8_t {
  kTranslation,  ///< Median of the camera-motion vectors (robust, cheap).
  kSimilarity,   ///< cv::estimateAffinePartial2D (RANSAC) on the camera-motion vectors: shift,
                 ///< rotation and scale.
};

/// @brief The camera motion between two frames and the flow statistics behind it.
struct GlobalMotion {
  cv::Matx23d transform = cv::Matx23d(1, 0, 0, 0, 1, 0);  ///< Previous -> current pixel coords.
  cv::Point2d shift{0, 0};      ///< Translation part of `transform`, pixels.
  bool valid = false;           ///< Enough tracks to estimate (else identity is assumed).
  bool compensated = false;     ///< The previous frame was warped (motion above tolerance).
  int features = 0;             ///< Shi-Tomasi corners found in the previous frame.
  int tracked = 0;              ///< Corners Lucas-Kanade tracked into the current frame.
  int camera_vectors = 0;       ///< Tracks classified as camera motion.
  int moving_vectors = 0;       ///< Tracks classified as object motion (longer than median+C).
  double median_length_px = 0;  ///< Median of the classified lengths (full-resolution pixels).
  cv::Rect valid_region;        ///< Part of the current frame that the warped previous covers.
  std::vector<cv::Point2f> moving_points;  ///< Current-frame positions of the object tracks.
};

/// @brief Rejects camera motion (paper): Shi-Tomasi corners of the previous frame are tracked
/// into the current one with pyramidal Lucas-Kanade; vectors shorter than median + C are camera
/// motion, a global model is fitted to them, and the previous frame is warped onto the current
/// one so that differencing does not see the camera move. Tracks longer than median + C are
/// object motion; their end points are reported so a mask can be gated by them.
class CameraMotionRejector {
 public:
  /// @brief Configuration; keys are reported under "camera_motion.".
  struct Params {
    int max_features = 400;       ///< Shi-Tomasi: at most this many corners.
    double quality_level = 0.01;  ///< Shi-Tomasi: relative corner-quality threshold (0, 1).
    double min_distance_px = 10;  ///< Shi-Tomasi: minimum corner spacing (full-res pixels).
    int block_size = 3;           ///< Shi-Tomasi: covariation window.
    int lk_window = 21;           ///< Lucas-Kanade window side (odd, at the working scale).
    int lk_levels = 3;            ///< Lucas-Kanade pyramid levels above the base.
    double c_px = 0.5;            ///< C (paper: 0.5 px), full-resolution pixels.
    FlowRule rule = FlowRule::kResidual;
    GlobalModel model = GlobalModel::kTranslation;
    double scale = 1.0;         ///< Corners and flow run on the frame resized by this factor
                                ///< in (0, 1]; all outputs are in full-resolution pixels.
    int min_tracks = 8;         ///< Fewer camera-motion tracks: identity, valid = false.
    double tolerance_px = 0.1;  ///< No warp when every pixel moves less than this.

    /// @brief Range checks.
    config::Issues validate() const;
  };

  /// @brief Builds the rejector; `params` must validate (throws std::invalid_argument).
  explicit CameraMotionRejector(const Params& params);

  /// @brief Stateless: estimates the camera motion from `previous` to `current` (grey, equal
  /// size). Builds both pyramids; process() reuses the previous one.
  GlobalMotion estimate(const cv::Mat& previous, const cv::Mat& current);
  /// @brief Warps `previous` onto the current frame with `motion.transform` (bilinear, border
  /// replicated); a shallow copy when motion.compensated is false.
  static void compensate(const cv::Mat& previous, const GlobalMotion& motion, cv::Mat& aligned);
  /// @brief Feeds the next grey frame; returns false for the first one. On true, `motion` is the
  /// camera motion from the previous frame and `aligned_previous` that frame warped onto this
  /// one (the input of a two-frame difference).
  bool process(const cv::Mat& gray, GlobalMotion& motion, cv::Mat& aligned_previous);
  /// @brief Forgets the previous frame.
  void reset();
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  void build_pyramid(const cv::Mat& gray, cv::Mat& work, std::vector<cv::Mat>& pyramid) const;
  GlobalMotion track(const cv::Mat& prev_work, const std::vector<cv::Mat>& prev_pyramid,
                     const std::vector<cv::Mat>& cur_pyramid, cv::Size full_size);

  Params params_;
  bool have_previous_ = false;
  cv::Mat previous_;  // full-resolution grey previous frame
  cv::Mat prev_work_;
  cv::Mat cur_work_;
  std::vector<cv::Mat> prev_pyramid_;
  std::vector<cv::Mat> cur_pyramid_;
  std::vector<cv::Point2f> prev_points_;
  std::vector<cv::Point2f> cur_points_;
  std::vector<std::uint8_t> status_;
  std::vector<float> errors_;
};

/// @brief What MotionPipeline::process() reports besides the mask.
struct MotionDiagnostics {
  GlobalMotion camera;             ///< Camera motion (identity when stabilisation is off).
  double difference_fraction = 0;  ///< Fraction of pixels set in the difference mask.
  double moving_fraction = 0;      ///< Fraction of pixels set in the final mask.
};

/// @brief One pipeline step's output.
struct MotionResult {
  bool ready = false;  ///< False until enough frames were seen (2, or 3 for kThreeFrame).
  cv::Mat difference;  ///< Two- or three-frame mask on the stabilised frames.
  cv::Mat mask;        ///< Final mask: difference, AND KNN foreground, gated by tracks.
  MotionDiagnostics diagnostics;
};

/// @brief stabilise (CameraMotionRejector) -> two/three-frame difference -> KNN refinement ->
/// optional gating by object-motion tracks. Each stage is enabled in Params.
///
/// With stabilisation the previous frame is warped onto the current one before differencing;
/// for the three-frame difference, the previous step's binary difference (in previous-frame
/// coordinates) is warped the same way (nearest neighbour). Pixels outside the region the warped
/// frame covers are never reported as moving.
class MotionPipeline {
 public:
  /// @brief Which difference the pipeline computes.
  enum class Difference : std::uint8_t { kTwoFrame, kThreeFrame };

  /// @brief Configuration; keys are reported under "motion.".
  struct Params {
    Difference difference = Difference::kTwoFrame;
    DifferenceParams mask;                ///< Threshold, blur and clean-up.
    bool stabilise = true;                ///< Camera-motion rejection before differencing.
    CameraMotionRejector::Params camera;  ///< Used when stabilise.
    bool knn = false;                     ///< AND with the KNN foreground.
    KnnRefinement::Params knn_params;     ///< Used when knn.
    bool gate_by_tracks = false;          ///< Keep only connected mask regions with an
                                          ///< object-motion track within gate_radius_px (needs
                                          ///< stabilise).
    int gate_radius_px = 12;

    /// @brief Range checks of every enabled stage.
    config::Issues validate() const;
  };

  /// @brief Builds the pipeline; `params` must validate (throws std::invalid_argument).
  explicit MotionPipeline(const Params& params);

  /// @brief Feeds the next frame (grey or BGR). The returned reference stays valid until the
  /// next call; its matrices are reused between calls.
  const MotionResult& process(const cv::Mat& frame);
  /// @brief Forgets all history (including the KNN model).
  void reset();
  /// @brief The configuration in use.
  const Params& params() const noexcept { return params_; }

 private:
  void gate(const std::vector<cv::Point2f>& points);

  Params params_;
  ThreeFrameMotion three_;
  CameraMotionRejector camera_;
  std::unique_ptr<KnnRefinement> knn_;
  int frames_ = 0;
  cv::Mat scratch_;
  cv::Mat current_;
  cv::Mat previous_;
  cv::Mat aligned_;
  cv::Mat binary_;
  cv::Mat binary_prev_;
  cv::Mat binary_prev_aligned_;
  cv::Mat labels_;
  std::vector<std::uint8_t> keep_;
  MotionResult result_;
};

}  // namespace evfuse::vision
