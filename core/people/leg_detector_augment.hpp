#pragma once
// Training-data augmentation for the leg classifier: a real scan as the same scanner
// would have recorded it from farther away.
//
// The annotated real recordings have almost no leg beyond 5 m (p90 4.3 m), so a model
// trained on them alone never accepts a far leg, although a scanner sees legs out to its
// 10 m cut-off (docs/eval/legs.md, "Tried and dropped"). recede_scan moves the scanner
// back along its own -x axis and re-samples the recorded surfaces: each segment of the
// real scan (consecutive points closer than link_m) is a polyline, every beam of the
// original angular grid is intersected with those polylines from the new origin, the
// nearest hit is the new range, and range noise is added so that the total noise follows
// the scanner's model (sd grows with range) given the noise the original points already
// carry. A leg 2 m away becomes a leg 2 + back_m away with the same shape, seen with
// fewer points, and the scene around it (the other leg, clutter, walls) moves with it.
//
// Pure function, deterministic for a given seed (std::mt19937_64 + Box-Muller, no
// library distributions, so the same on every standard library).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hal/types.hpp"

namespace att::core::people {

struct RecedeParams {
  /// How far the virtual scanner sits behind the real one (m, along -x of the scan frame).
  double back_m = 2.0;
  /// Consecutive points closer than this are one surface (m); the segmentation's jump.
  double link_m = 0.13;
  /// Only surfaces in front of the real scanner (x >= this, scan frame, m) are kept:
  /// what was beside or behind the real scanner would be in front of or around the
  /// virtual one, seen from a side nobody recorded.
  double min_x_m = 0.3;
  /// Range noise of the scanner at 10 m (m); below 10 m it is
  /// noise_sd_m * (0.15 + 0.085 r), the simulator's UTM-30LX model (drivers/sim/laser.cpp).
  double noise_sd_m = 0.01;
  /// The recorded surfaces are first scaled by this about the real scanner (1 = as
  /// recorded): 1.3 turns a leg 0.11 m across at 2 m into one 0.14 m across at 2.6 m
  /// (the people of the training bags have narrower legs than those of the held-out
  /// bag; docs/eval/legs.md, "Tried and dropped").
  double scale = 1.0;
  /// Angular step of the virtual scanner (rad); 0 = the input scan's. With e.g. 0.25 deg
  /// (a UTM-30LX) the output goes through the detector's resampling to the reference
  /// grid (scan_to_reference_points) as a real or simulated UTM-30LX scan does.
  double increment_rad = 0.0;
  std::uint64_t seed = 1;
  /// Recorded points within radius_m of centre_m (scan frame, before scaling) are moved
  /// by offset_m before re-sampling: e.g. one leg of an annotated pair moved away from
  /// the other, as a scan plane nearer the floor sees a walker's legs farther apart.
  struct Move {
    Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();
    double radius_m = 0.0;
    Eigen::Vector2d offset_m = Eigen::Vector2d::Zero();
  };
  std::vector<Move> moves;
};

/// Range noise standard deviation at range r (m) for the model above.
double recede_noise_sd(const RecedeParams& p, double range_m);

/// `scan` as seen from p.back_m behind: same field of view (angular step
/// p.increment_rad if set, else the input's), range limits and header;
/// beams that hit nothing are +inf (invalid). Intensities are dropped.
hal::LaserScan recede_scan(const hal::LaserScan& scan, const RecedeParams& p);

}  // namespace att::core::people
