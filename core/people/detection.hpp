#pragma once
// What the laser detectors hand to the tracker. Positions are in the frame of the scan
// they came from unless stated otherwise (the tracker transforms them to base/odom).
#include <Eigen/Core>
#include <vector>

#include "hal/time.hpp"

namespace att::core::people {

struct Detection {
  enum class Kind { kLeg, kTorso };
  Kind kind = Kind::kLeg;
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance_m2 = Eigen::Matrix2d::Identity() * 0.01;
  double confidence = 1.0;  ///< classifier score in [0, 1]
  double width_m = 0.0;
  /// Legs only: the segment is a whole person's lower body (both legs in one segment,
  /// or a coat over both; LegClass::kTwoLegs), so the position is the person's centre.
  bool two_leg_segment = false;
};

using Detections = std::vector<Detection>;

}  // namespace att::core::people
