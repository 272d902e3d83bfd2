#pragma once
// A person hypothesis as the rest of the system sees it (daemon, gaze, socket).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hal/time.hpp"

namespace att::core::people {

enum class TrackState { kCandidate, kVerified };
inline const char* to_string(TrackState s) { return s == TrackState::kVerified ? "verified" : "candidate"; }

struct Track {
  std::uint32_t id = 0;
  TrackState state = TrackState::kCandidate;
  hal::Time stamp{};
  Eigen::Vector2d position_odom_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_odom_m_s = Eigen::Vector2d::Zero();
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Identity();  ///< [x y vx vy] in odom
  Eigen::Vector2d position_base_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_base_m_s = Eigen::Vector2d::Zero();
  double detection_rate = 0.0;   ///< recent fraction of scans with an associated detection
  int times_viewed = 0;          ///< gaze visits
  int verifications = 0;         ///< face/upper-body confirmations
  double face_height_m = 0.0;    ///< 0 = unknown
  hal::Time first_seen{};
  hal::Time verified_at{};
  // Additive extensions (tracking engineer):
  Eigen::Matrix4d covariance_base = Eigen::Matrix4d::Identity();  ///< [x y vx vy] in base
  hal::Time last_detected{};     ///< last scan with an associated leg or torso detection
  int legs_associated = 0;       ///< leg detections associated in the latest scan (0..)
  bool torso_associated = false; ///< a torso detection was associated in the latest scan
};

using Tracks = std::vector<Track>;

}  // namespace att::core::people
