#pragma once
// attention-eval subcommands; each area owns one .cpp file defining its functions.
namespace att::eval {
int legs(int argc, char** argv);        // legs.cpp      (issue 4, laser detection)
int track_bag(int argc, char** argv);   // tracking.cpp  (issue 4, tracker)
int tracking(int argc, char** argv);    // tracking.cpp
int pointing(int argc, char** argv);    // pointing.cpp  (issue 5)
int gestures(int argc, char** argv);    // pointing.cpp
int showing(int argc, char** argv);     // showing.cpp   (issue 6)
}  // namespace att::eval
