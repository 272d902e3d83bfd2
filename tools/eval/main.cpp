// attention-eval: the evaluation experiments. Results on stdout (text, or JSON with
// --json), progress and logs on stderr.
#include "tools/common/cli.hpp"
#include "tools/eval/commands.hpp"

int main(int argc, char** argv) {
  using namespace att;
  return tools::dispatch(
      "attention-eval", "Evaluates attentiond's algorithms on real recordings and simulated scenarios.",
      {
          {"legs", "leg detector precision/recall/AP on held-out annotated scans", eval::legs},
          {"track-bag", "run the tracker over a recorded ROS 1 bag or MCAP file (CSV, CLEAR-MOT)", eval::track_bag},
          {"tracking", "CLEAR-MOT and verification times on simulated scenarios", eval::tracking},
          {"pointing", "pointing accuracy experiment (paper Table I, Fig. 5)", eval::pointing},
          {"gestures", "HMM gesture recognition experiment (paper VI-B)", eval::gestures},
          {"showing", "showing-gesture recognition experiment (paper VI-C)", eval::showing},
      },
      argc, argv);
}
