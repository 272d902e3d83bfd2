// attention-train: rebuilds the shipped models from data.
#include "tools/common/cli.hpp"
#include "tools/train/commands.hpp"

int main(int argc, char** argv) {
  using namespace att;
  return tools::dispatch("attention-train", "Trains the models attentiond ships.",
                         {
                             {"legs", "leg classifier from the annotated leg_tracker bags", train::legs},
                             {"annotate-legs", "semi-automatic person labels for a stationary scanner's recording", train::annotate_legs},
                             {"pointing", "pointing-phase HMMs from labelled simulated sequences", train::pointing},
                             {"objects", "object database from a folder of reference images", train::objects},
                         },
                         argc, argv);
}
