#pragma once
// Textures for the simulated world: face photographs (drivers/sim/assets/faces, cropped
// around the face and mapped onto heads) and object textures (image files or a
// procedural label). Loading uses OpenCV; results are immutable and may be shared.
#include <memory>
#include <string>
#include <vector>

#include "drivers/sim/scene.hpp"

namespace att::sim {

/// Directory with the simulator's assets: $ATT_SIM_ASSETS if set, else the source
/// tree's drivers/sim/assets, else the installed share/attentiond/sim.
std::string sim_asset_dir();

struct FaceAsset {
  std::string name;
  bool frontal = true;
  Texture texture;          ///< crop around the face; aspect = face_width_m / face_height_m
  Texture mirrored;         ///< horizontally flipped crop
  double face_width_m = 0.155, face_height_m = 0.205;
};

/// All faces of sim_asset_dir()/faces/faces.yaml, loaded once per process (cached,
/// thread-safe). Throws std::runtime_error if the assets are missing.
const std::vector<FaceAsset>& face_assets();

/// Loads an image file as a texture, scaled so that its larger side is at most max_px.
/// Throws std::runtime_error if the file cannot be read.
Texture load_texture(const std::string& path, int max_px = 256);

/// A procedural texture: the text on a background of the given colour, with a border.
Texture label_texture(const std::string& text, Bgr colour, int width_px = 128, int height_px = 160);

/// A copy with brightness scaled and colour tinted (for giving people different looks
/// from few photos). gain multiplies, tint is added per channel.
Texture tinted(const Texture& t, double gain, Bgr tint_add);

}  // namespace att::sim
