#pragma once
// Test support (tests and benchmarks only): a view of an object texture as the colour
// camera might see it -- scaled to a given width, rotated in plane, perspective-skewed,
// brightness-scaled, on a cluttered background, with pixel noise. Header-only.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace att::core::showing::synthetic {

struct ViewParams {
  int width_px = 70;         ///< object width in the view
  double angle_deg = 0;      ///< in-plane rotation
  double skew = 0.0;         ///< perspective: one side shrinks by this fraction
  double brightness = 1.0;   ///< multiplies the texture
  double noise_sd = 2.0;     ///< grey levels
  int margin_px = 12;        ///< background around the object
  unsigned seed = 1;
};

/// Returns the view; `mask` (if given) is 255 on the object.
inline cv::Mat make_view(const cv::Mat& texture, const ViewParams& v, cv::Mat* mask = nullptr) {
  const double s = static_cast<double>(v.width_px) / texture.cols;
  const int w = v.width_px, h = std::max(8, static_cast<int>(texture.rows * s));
  const int side = static_cast<int>(std::ceil(std::hypot(w, h))) + 2 * v.margin_px;
  cv::Mat out(side, side, CV_8UC3);
  cv::RNG rng(v.seed);
  // background: muted grey-brown blobs (a room, a shirt)
  out.setTo(cv::Scalar(90, 100, 110));
  for (int i = 0; i < 12; ++i)
    cv::circle(out, {rng.uniform(0, side), rng.uniform(0, side)}, rng.uniform(5, side / 3),
               cv::Scalar(rng.uniform(40, 140), rng.uniform(40, 140), rng.uniform(40, 140)), cv::FILLED);
  // corners of the object in the view: scaled, skewed, rotated about the centre
  const cv::Point2f c(side / 2.f, side / 2.f);
  std::vector<cv::Point2f> dst = {{-w / 2.f, -h / 2.f}, {w / 2.f, -h / 2.f * float(1 - v.skew)},
                                  {w / 2.f, h / 2.f * float(1 - v.skew)}, {-w / 2.f, h / 2.f}};
  const double a = v.angle_deg * CV_PI / 180;
  for (auto& p : dst) p = c + cv::Point2f(float(p.x * std::cos(a) - p.y * std::sin(a)), float(p.x * std::sin(a) + p.y * std::cos(a)));
  const std::vector<cv::Point2f> src = {{0, 0}, {float(texture.cols), 0}, {float(texture.cols), float(texture.rows)},
                                        {0, float(texture.rows)}};
  const cv::Mat H = cv::getPerspectiveTransform(src, dst);
  cv::Mat tex;
  texture.convertTo(tex, -1, v.brightness, 0);
  cv::Mat warped, m;
  cv::warpPerspective(tex, warped, H, out.size(), cv::INTER_AREA);
  cv::warpPerspective(cv::Mat(texture.size(), CV_8U, cv::Scalar(255)), m, H, out.size(), cv::INTER_NEAREST);
  warped.copyTo(out, m);
  cv::Mat noise(out.size(), CV_16SC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, v.noise_sd);
  cv::Mat o16;
  out.convertTo(o16, CV_16SC3);
  o16 += noise;
  o16.convertTo(out, CV_8UC3);
  if (mask) *mask = m;
  return out;
}

}  // namespace att::core::showing::synthetic
