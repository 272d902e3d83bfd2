#pragma once
// Scenario building blocks shared by tests and evaluations that build their scenarios in
// code (the showing-gesture test and `attention-eval showing` built the same room and
// the same stand/show script by hand).
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "drivers/sim/world.hpp"

namespace att::sim {

/// A plain room: four walls (2.5 m tall, 0.1 m thick, grey-blue, reflectivity 0.6) around
/// x in [x_min_m, x_max_m], y in [-half_width_m, half_width_m] (world), no furniture. The
/// robot starts at the origin facing +x. The defaults are the room of
/// config/scenarios/showing.yaml.
Scenario plain_room(const std::string& name, std::uint64_t seed, double x_min_m = -1.5, double x_max_m = 4.0,
                    double half_width_m = 2.5);

/// A person's script that stands for first_stand_s, then shows each object in turn
/// (a show action of show_s each, followed by between_s of standing). Appended to
/// p.script. Returns the script's total duration (s).
double add_show_script(PersonSpec& p, const std::vector<std::string>& objects, double first_stand_s = 1.5,
                       double show_s = 4.0, double between_s = 1.0);

/// Head joints (torso yaw 0) that point the ToF camera's optical axis at a point in the
/// base frame, within the joint limits (a few fixed-point steps on pan and tilt).
std::array<double, hal::kJointCount> aim_tof_at(const hal::RobotGeometry& g, const Eigen::Vector3d& target_base);

/// Where a person who stands at p.start_m facing the robot holds a shown object (0.72 of
/// the height, 0.3 m in front of the torso towards a robot at the origin looking along
/// +x): the fixed gaze point of the showing test and evaluation (base frame = world).
Eigen::Vector3d show_region(const PersonSpec& p);

}  // namespace att::sim
