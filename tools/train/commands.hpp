#pragma once
// attention-train subcommands; each area owns one .cpp file.
namespace att::train {
int legs(int argc, char** argv);      // legs.cpp     (issue 4)
int annotate_legs(int argc, char** argv);  // annotate_legs.cpp (issue 16)
int pointing(int argc, char** argv);  // pointing.cpp (issue 5)
int objects(int argc, char** argv);   // objects.cpp  (issue 6)
}  // namespace att::train
