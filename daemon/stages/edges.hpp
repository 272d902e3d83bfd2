#pragma once
// Records that travel on the edges between the stages (docs/architecture.md, "Thread
// edges"), and the rules the stages share.
#include <Eigen/Core>
#include <cstdint>

#include "core/people/track.hpp"
#include "hal/time.hpp"

namespace att::daemon {

/// server -> gaze (EventRing<LookAt>): a look_at request of the command socket.
struct LookAt {
  enum class Kind : std::uint8_t { kPerson, kPoint, kCancel } kind = Kind::kCancel;
  std::uint32_t person = 0;
  double point[3] = {0, 0, 0};  ///< odom frame
  double duration_s = 0;
};

/// vision -> tracker (EventRing<VerifiedTrack>): a face / upper body found on a track.
struct VerifiedTrack {
  std::uint32_t id = 0;
  hal::Time stamp{};
  double face_height_m = 0;
};

/// gesture -> gaze (LatestBox<GestureFocus>): what the gesture thread is attending to
/// (issue 6: keep the face and the hand / shown object in the ToF camera's view while a
/// gesture is going on).
struct GestureFocus {
  bool active = false;
  std::uint32_t person = 0;
  Eigen::Vector3d head_odom_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d hand_odom_m = Eigen::Vector3d::Zero();  ///< pointing hand or shown object
  hal::Time until{};
};

/// Tracks a box holds without reallocating.
inline constexpr std::size_t kMaxTracks = 64;

inline std::int64_t ns(hal::Time t) { return t.time_since_epoch().count(); }

}  // namespace att::daemon
