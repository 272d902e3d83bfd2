// attention-train objects: builds the object database the daemon's showing-gesture
// recogniser loads (issue 6): per object an H-S colour histogram and multi-scale SIFT
// features of its reference images.
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <filesystem>
#include <cstring>
#include <string>
#include <vector>

#include "core/showing/recogniser.hpp"
#include "tools/train/commands.hpp"

namespace att::train {

namespace {
void usage() {
  std::printf(
      "usage: attention-train objects --images DIR --out FILE [--exclude a,b,...] [--cylinders a,b,...]\n"
      "Builds the object database for showing-gesture recognition.\n"
      "  --images DIR   reference images: DIR/<name>/*.png|jpg (several views) or DIR/<name>.png|jpg\n"
      "  --out FILE     database file (cv::FileStorage; .yml.gz is compressed)\n"
      "  --exclude L    comma-separated object names to leave out (e.g. the unknown-object\n"
      "                 test objects detergent,ketchup,sponge of config/objects)\n"
      "  --cylinders L  objects whose image is a label wrapped around a cylinder (8 views\n"
      "                 of the visible half are stored); default: shape: cylinder in\n"
      "                 DIR/objects.yaml if it exists\n"
      "Prints one line per object (name, images, features) on stdout as CSV.\n");
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a <= s.size()) {
    const std::size_t b = s.find(',', a);
    const std::string item = s.substr(a, b == std::string::npos ? std::string::npos : b - a);
    if (!item.empty()) out.push_back(item);
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}
}  // namespace

int objects(int argc, char** argv) {
  std::string images, out;
  std::vector<std::string> exclude, cylinders;
  bool cylinders_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      usage();
      return 0;
    } else if (a == "--images" && i + 1 < argc) {
      images = argv[++i];
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--exclude" && i + 1 < argc) {
      exclude = split(argv[++i]);
    } else if (a == "--cylinders" && i + 1 < argc) {
      cylinders = split(argv[++i]);
      cylinders_given = true;
    } else {
      std::fprintf(stderr, "attention-train objects: error: unknown or incomplete argument '%s'\n", a.c_str());
      return 1;
    }
  }
  if (images.empty() || out.empty()) {
    std::fprintf(stderr, "attention-train objects: error: --images and --out are required (see --help)\n");
    return 1;
  }
  if (!cylinders_given && std::filesystem::exists(images + "/objects.yaml")) {
    try {
      for (const auto& o : YAML::LoadFile(images + "/objects.yaml")["objects"])
        if (o["shape"] && o["shape"].as<std::string>() == "cylinder") cylinders.push_back(o["name"].as<std::string>());
    } catch (const YAML::Exception& e) {
      std::fprintf(stderr, "attention-train objects: error: %s/objects.yaml: %s\n", images.c_str(), e.what());
      return 1;
    }
  }
  const core::showing::RecogniseParams p;
  const auto db = core::showing::ObjectDatabase::from_folder(images, p, exclude, cylinders);
  db.save(out);
  std::printf("name,images,views,cylinder,features\n");
  for (const auto& m : db.objects())
    std::printf("%s,%d,%zu,%d,%d\n", m.name.c_str(), m.images, m.view_sizes.size(), static_cast<int>(m.cylinder),
                m.descriptors.rows);
  std::fprintf(stderr, "attention-train objects: %zu objects -> %s\n", db.objects().size(), out.c_str());
  return 0;
}

}  // namespace att::train
