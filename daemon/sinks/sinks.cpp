// The sinks the settings and options turn on. Each sink is added here, once, in the
// order its thread is started; the daemon's wiring knows only the Sink interface.
#include "daemon/daemon.hpp"
#include "daemon/settings.hpp"
#include "daemon/sinks/foxglove_sink.hpp"
#include "daemon/sinks/record.hpp"
#include "daemon/sinks/sink.hpp"
#ifdef ATT_HAVE_DDS
#include "daemon/sinks/ros2.hpp"
#endif

namespace att::daemon {

std::vector<WiringEdge> output_wiring(const OutputStream& output, const std::vector<std::string>& roles) {
  std::vector<WiringEdge> w;
  auto edge = [&w](std::string from, std::string to, std::string what, const char* policy) {
    w.push_back({std::move(from), std::move(to), std::move(what), policy});
  };
  const char* per_sink = "drop-newest, per sink";
  const char* latest = "latest wins, per sink";
  edge("tracker", "output", "tracks", latest);
  edge("tracker", "output", "person events", per_sink);
  edge("gesture", "output", "gesture events", per_sink);
  edge("watchdog", "output", "lifecycle events", per_sink);
  edge("server", "output", "client events", per_sink);
  for (const auto& r : roles) edge(r, "output", "health events", per_sink);
  for (const auto& r : roles) {
    if (r == "odometry" || r == "joints") edge(r, "output", r, latest);
  }
  for (const auto& r : roles) {
    if (r != "odometry" && r != "joints") edge(r, "output", "samples (if a sink asks)", per_sink);
  }
  for (const auto& sink : output.sinks()) {
    for (std::size_t i = 0; i < kTopicCount; ++i) {
      const auto t = static_cast<Topic>(i);
      if (sink->consumes().test(i))
        edge("output", sink->name(), to_string(t), t == Topic::kEvents || t >= Topic::kScanLow ? per_sink : latest);
    }
  }
  return w;
}

std::vector<std::unique_ptr<Sink>> make_sinks(const Settings& settings, const Options& opt) {
  std::vector<std::unique_ptr<Sink>> out;
  FoxgloveParams fox = settings.foxglove;
  if (!opt.foxglove.empty()) apply_listen_flag(opt.foxglove, fox);
  if (fox.enabled) out.push_back(make_foxglove_sink(settings.geometry, fox, opt.fake));
  if (auto r = make_record_sink(settings, opt)) out.push_back(std::move(r));
  if (settings.ros2.enabled || opt.ros2) {
#ifdef ATT_HAVE_DDS
    out.push_back(make_ros2_sink(settings.ros2, settings.geometry, opt.fake));
#else
    throw std::runtime_error("ros2: this attentiond was built without Cyclone DDS (tools/setup.sh installs it)");
#endif
  }
  for (const auto& make : opt.extra_sinks) out.push_back(make());
  return out;
}

}  // namespace att::daemon
