#pragma once
// Body segmentation on an organized ToF point cloud (paper V-2, V-3): jump-edge
// filtering, region growing from the head over the pixel neighbourhood with a 3D
// distance criterion and the upper-body bounds, abdomen diameter, arm segments and
// hand / elbow / shoulder from the geodesic cost (distance travelled from the head).
// All points are in the camera optical frame; "up" is the world's up direction
// expressed in that frame (from the caller's pose), so the bounds are vertical even when
// the head tilts. Buffers are members and reused: no allocation per frame once the
// image size is known. Not thread-safe.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/pointing/params.hpp"
#include "hal/types.hpp"

namespace att::core::pointing {

/// Organized point cloud (row-major, width x height), optical frame, metres.
struct Cloud {
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint8_t> valid;  ///< 1 = the depth was valid
  std::vector<float> depth_in, depth_filtered;  ///< scratch of make_cloud's median filter
  const Eigen::Vector3f& at(int u, int v) const { return points[static_cast<std::size_t>(v) * width + u]; }
  bool ok(int u, int v) const { return valid[static_cast<std::size_t>(v) * width + u] != 0; }
};

/// Back-projects a ToF frame (depth = optical z) into an organized cloud. Reuses buffers.
/// median_ksize 3 or 5: median-filter the depth first (ToF depth noise at 2-3 m is a few
/// cm; the SR4000 firmware filters likewise); 0 = raw. Invalid pixels stay invalid.
/// min_amplitude_at_1m > 0 (not in the paper): a pixel is also invalid when its amplitude
/// times its squared range, relative to f.amplitude_max, is below this: the amplitude a
/// surface would return at 1 m, i.e. a threshold on the surface's reflectivity that is
/// the same at every distance (a ToF amplitude falls with 1/r^2; a fixed amplitude
/// threshold drops dark clothes beyond ~2.7 m and hair and faces beyond ~3.5 m).
void make_cloud(const hal::TofFrame& f, Cloud& out, int median_ksize = 0, double min_amplitude_at_1m = 0);

/// Pixel rectangle [u0, u1) x [v0, v1).
struct PixelRect {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
};

/// Depth-noise-aware thresholds: base + k * sd(z), sd(z) = sd_at_1m * z^2.
struct NoiseModel {
  float sd_at_1m_m = 0.0f;
  float k = 3.0f;
  float at(float base_m, float z) const { return base_m + k * sd_at_1m_m * z * z; }
};

/// Jump-edge filter after Fuchs & May: pixel i is a jump edge if, for some 8-neighbour
/// n, the segment p_i -> p_n makes an angle below `angle_rad` with the viewing ray
/// through p_i (the mixed pixels ToF cameras measure between foreground and background
/// lie on such segments). Segments shorter than noise.at(min_step_m, z) are within the
/// depth noise and never count. Sets edge[i] = 1 for jump edges inside roi (0 for the
/// others inside roi). Returns the number of jump-edge pixels.
int jump_edge_filter(const Cloud& c, const PixelRect& roi, double angle_rad, std::vector<std::uint8_t>& edge,
                     double min_step_m = 0.03, NoiseModel noise = {});

/// Pixel labels of the segmentation (debug views and tests).
enum Label : std::uint8_t {
  kLabelNone = 0,
  kLabelBody = 1,      ///< grown body, not abdomen, not arm
  kLabelAbdomen = 2,   ///< inside the abdomen's horizontal projection, >= 40 cm below the head
  kLabelHead = 3,      ///< within head_exclusion_m of the head centroid
  kLabelArm0 = 4,      ///< arm segment k has label kLabelArm0 + k
  kLabelEdge = 250,    ///< removed by the jump-edge filter
};

struct Arm {
  Eigen::Vector3f hand = Eigen::Vector3f::Zero();
  Eigen::Vector3f elbow = Eigen::Vector3f::Zero();
  Eigen::Vector3f shoulder = Eigen::Vector3f::Zero();
  int points = 0;
  float max_cost_m = 0;   ///< geodesic distance head -> fingertip
  float min_cost_m = 0;
  double phi_rad = 0;     ///< angle between shoulder -> hand and the downward axis
  /// Not in the paper: points of the segment within kBorderPx of the image border, and
  /// whether the hand (its maximum-cost band) is among them: the arm leaves the field of
  /// view, so the "hand" is where the image ends, not the hand.
  int border_points = 0;
  bool hand_at_border = false;
  /// Not in the paper: the hand is no free end of the arm: a pixel of its maximum-cost
  /// band touches a torso / abdomen pixel within the growth step (the segment was cut by
  /// the torso labels and goes on into the torso: a hanging upper arm cut at the abdomen
  /// level, a hand resting on the chest). Its "hand" is the cut, not the hand.
  bool hand_cut = false;
};

struct BodyResult {
  bool ok = false;                   ///< body grown from the head
  int body_points = 0;
  int edge_points = 0;
  int above_head_points = 0;         ///< body points more than 0.25 m above the head (head plausibility)
  PixelRect roi;                     ///< where the filter and the growth ran
  Eigen::Vector3f head = Eigen::Vector3f::Zero();
  Eigen::Vector3f abdomen_centre = Eigen::Vector3f::Zero();  ///< axis point of the abdomen disc, 50 cm below the head
  float abdomen_diameter_m = 0;
  std::vector<Arm> arms;             ///< reserved; size = arms found
  int pointing_arm = -1;             ///< index into arms (largest phi), -1 = none
  std::vector<std::uint8_t> label;   ///< per pixel, see Label
  std::vector<float> cost_m;         ///< per pixel geodesic cost (body pixels only)
};

class BodySegmenter {
 public:
  explicit BodySegmenter(BodyParams p = {});
  const BodyParams& params() const { return p_; }
  /// Segments the body of the person whose head centroid is `head` (optical frame).
  /// up: unit world-up vector in the optical frame. intr: for the ROI projection.
  /// Returns out.ok = false if no valid pixel near the head.
  void segment(const Cloud& c, const hal::Intrinsics& intr, const Eigen::Vector3f& head,
               const Eigen::Vector3f& up, BodyResult& out);
  /// Body height (floor to head top) of the person segmented next, for the anatomical
  /// elbow (BodyParams::elbow_from_hand_height_ratio); <= 0 = unknown (median-cost elbow).
  void set_body_height(float h_m) { body_height_m_ = h_m; }

 private:
  BodyParams p_;
  float body_height_m_ = 0;
  std::vector<int> parent_;  ///< region-growing parent of each body pixel (-1 = seed)
  std::vector<std::uint8_t> edge_;
  std::vector<int> queue_;
  std::vector<int> comp_;
  std::vector<int> bridge_src_;    ///< shoulder bridge: body pixel each visited pixel was reached from
  std::vector<int> bridge_queue_;
  std::vector<std::uint8_t> bridge_steps_;
  std::vector<std::uint8_t> bridge_max_, bridge_max_nd_;  ///< search length of each source pixel
  std::vector<int> bridge_touched_;  ///< pixels whose bridge_src_ the search set (reset after it)
  std::vector<std::uint8_t> bridge_depth_steps_;  ///< ... of them through pixels with depth
  std::vector<float> scratch_;
  std::vector<int> bin_count_, bin_fill_, order_;
  std::vector<float> bin_half_, bin_front_, bin_front_tmp_;
  std::vector<int> comp_start_, comp_root_, comp_order_, group_px_;
};

}  // namespace att::core::pointing
