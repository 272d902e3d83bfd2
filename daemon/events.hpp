#pragma once
// Perception events: what subscribers of the command socket and the --fake console
// receive. Records are trivially copyable (fixed-size text) so real-time threads can
// push them through an EventRing without allocating; the server turns them into JSON.
#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "hal/time.hpp"

namespace att::daemon {

enum class EventKind : std::uint8_t {
  kPersonAppeared,
  kPersonVerified,
  kPersonLost,
  kPointing,
  kShowing,
  kDriverFault,
  kDriverRecovered,
  kScenarioEnd,
  kClientDropped,  ///< the command server disconnected a client that stopped reading
};

/// Event stream names (subscribe topics). person_* -> "persons", pointing -> "pointing",
/// showing -> "showing", driver_* and client_dropped -> "faults", scenario_end -> "lifecycle".
const char* to_string(EventKind k);
const char* topic(EventKind k);
inline constexpr std::array<const char*, 5> kTopics{"persons", "pointing", "showing", "faults", "lifecycle"};

template <std::size_t N>
struct FixedText {
  std::array<char, N> buf{};
  void set(std::string_view s) {
    const std::size_t n = s.size() < N - 1 ? s.size() : N - 1;
    std::memcpy(buf.data(), s.data(), n);
    buf[n] = '\0';
  }
  std::string_view view() const { return std::string_view(buf.data()); }
};

struct Event {
  EventKind kind = EventKind::kPersonAppeared;
  std::uint64_t seq = 0;        ///< output stream sequence number (1, 2, ...; daemon/output.hpp)
  hal::Time stamp{};            ///< sample time the event refers to (steady clock)
  std::uint32_t person_id = 0;  ///< track id (persons, gestures: the gesturing person if known)
  FixedText<48> name;           ///< target (pointing), object (showing), device role (faults)
  FixedText<128> detail;        ///< fault reason; "unknown" for an unrecognised object
  double x_m = 0, y_m = 0, z_m = 0;   ///< person: odom frame; gesture target/object: odom frame
  double vx_m_s = 0, vy_m_s = 0;      ///< persons
  double distance_m = 0;              ///< pointing: target distance to the ray; showing: object distance
  double angle_rad = 0;               ///< pointing: angle between ray and target direction
  double score = 0;                   ///< showing: recognition score; pointing: 1
  double size_m[3] = {0, 0, 0};       ///< showing: object bounding-box size
  double ray_origin[3] = {0, 0, 0};   ///< pointing: eye (eye-hand ray origin), odom
  double ray_dir[3] = {0, 0, 0};      ///< pointing: unit direction, odom
  double elbow_origin[3] = {0, 0, 0}; ///< pointing: elbow (elbow-hand ray origin), odom
  double elbow_dir[3] = {0, 0, 0};    ///< pointing: elbow-hand unit direction, odom
};

/// JSON object {"event": kind, "seq": n, "t": seconds since `origin`, ...} (protocol.md).
nlohmann::json to_json(const Event& e, hal::Time origin);
/// One readable line for the --fake console.
std::string to_line(const Event& e, hal::Time origin);

}  // namespace att::daemon
