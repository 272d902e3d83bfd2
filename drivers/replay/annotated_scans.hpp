#pragma once
// Loading whole bags for offline tools (training, evaluation): every LaserScan of some
// topics, and scans paired with hand annotations (geometry_msgs/PoseArray of leg
// positions in the scan frame, as in leg_tracker's positive_*_extracted.bag).
// Stamps use the recorded time map (to_hal_time of the header stamp, or of the record
// time when the header stamp is zero).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "hal/types.hpp"

namespace att::drivers::replay {

struct AnnotatedScan {
  hal::LaserScan scan;
  std::vector<Eigen::Vector2d> annotations_m;  ///< (x, y) of each annotated pose
};

/// All LaserScan messages on `topics` (all LaserScan topics if empty), in time order.
/// Throws BagError / MessageError / std::runtime_error with the file name.
std::vector<hal::LaserScan> load_scans(const std::string& bag_path, const std::vector<std::string>& topics = {});

/// Every geometry_msgs/PoseArray message on `topic`, in file order, as its poses' (x, y).
/// Throws (with the file and topic) if the topic is missing or a message is malformed.
std::vector<std::vector<Eigen::Vector2d>> load_annotations(const std::string& bag_path, const std::string& topic);

/// Pairs the k-th scan with the k-th annotation message (file order; leg_tracker writes
/// them in lock step). Throws if the counts differ or a topic is missing.
std::vector<AnnotatedScan> load_annotated_scans(const std::string& bag_path,
                                                const std::string& scan_topic = "/training_scan",
                                                const std::string& annotation_topic = "/leg_cluster_positions");

}  // namespace att::drivers::replay
