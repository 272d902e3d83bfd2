#pragma once
// Object recognition from colour histograms plus local features (paper IV-2; the paper
// uses SURF as in its ref. [26]; we use OpenCV's SIFT, Debian's OpenCV has no SURF).
//
// ObjectDatabase: per object an H-S colour histogram (HSV hue x saturation, normalised to
// sum 1; brightness is left out so that lighting matters less) and SIFT keypoints +
// descriptors of its reference images, extracted at several scales (the object is seen
// small: 20-60 px wide). Stored with cv::FileStorage (".yml.gz" is compressed).
//
// Decision rule (calibrated in docs/eval/showing.md): for the objects best by histogram,
// SIFT matches (Lowe ratio test against the nearest descriptor of another surface point)
// verified per view by a RANSAC affine fit; score = w * hist_similarity +
// (1 - w) * inliers / (inliers + saturation). The best-scoring object is accepted only if
// it has >= min_inliers affine inliers (and inlier_margin x the second best's), a
// histogram similarity >= the minimum and a score >= accept_score; otherwise the result
// is "unknown" (with the best guess and its score) -- never silently the nearest known
// object.
#include <opencv2/core.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/showing/params.hpp"

namespace att::core::showing {

struct ObjectModel {
  std::string name;
  cv::Mat histogram;              ///< CV_32F hue_bins x saturation_bins, sums to 1
  std::vector<cv::Point2f> points;  ///< keypoint positions in their view's pixels
  std::vector<int> view;          ///< view index of each keypoint
  /// Each keypoint's position on the object's surface (pixels of its reference image;
  /// cylinder views mapped back onto the unrolled label; images 1e5 px apart): the same
  /// surface point seen in several overlapping views has (about) the same position.
  std::vector<cv::Point2f> label_points;
  cv::Mat descriptors;            ///< CV_32F N x 128 (stored as CV_8U)
  std::vector<cv::Size> view_sizes;  ///< size of each view (reference image or cylinder view)
  std::vector<float> view_elevation_deg;  ///< cylinder views: elevation they are seen from (else 0)
  int image_width = 0, image_height = 0;  ///< first reference image
  int images = 0;
  bool cylinder = false;
};

/// Views of a cylinder's label (the texture wraps the full circumference, u increasing
/// counter-clockwise seen from above, as drivers/sim maps it): the visible half seen
/// from `n` directions, foreshortened (view width = texture width / pi) and shaded,
/// from `elevation_rad` above the label's middle (orthographic: the label's rows sag
/// by R cos(a) sin(e) in the middle; rows outside the label are black).
std::vector<cv::Mat> cylinder_views(const cv::Mat& texture_bgr, int n, double elevation_rad = 0.0);

class ObjectDatabase {
 public:
  /// Adds an object from its reference images (BGR). Several images of one object
  /// (views, faces) are kept as separate views (one homography per view). cylinder:
  /// each image is a label wrapped around a cylinder; cylinder_views() of it are stored.
  void add(const std::string& name, const std::vector<cv::Mat>& images_bgr, const RecogniseParams& p,
           bool cylinder = false);
  /// Builds from DIR/<name>/*.png|jpg or DIR/<name>.png|jpg; names in `exclude` are skipped,
  /// names in `cylinders` are cylinder labels. Deterministic (sorted file order).
  /// Throws std::runtime_error if DIR has no images.
  static ObjectDatabase from_folder(const std::string& dir, const RecogniseParams& p,
                                    const std::vector<std::string>& exclude = {},
                                    const std::vector<std::string>& cylinders = {});
  /// Throws std::runtime_error (with the path) on failure.
  void save(const std::string& path) const;
  static ObjectDatabase load(const std::string& path);

  const std::vector<ObjectModel>& objects() const { return objects_; }
  bool empty() const { return objects_.empty(); }
  int hue_bins = 30, saturation_bins = 32;

 private:
  std::vector<ObjectModel> objects_;
};

/// H-S histogram (CV_32F, sums to 1) of the masked pixels (mask may be empty = all),
/// skin-coloured pixels (the holding hand) left out.
cv::Mat hs_histogram(const cv::Mat& bgr, const cv::Mat& mask, int hue_bins, int sat_bins);
/// 1 - Bhattacharyya distance, in [0, 1].
double histogram_similarity(const cv::Mat& a, const cv::Mat& b);

struct Candidate {
  std::string name;
  double score = 0;
  double histogram_similarity = 0;
  int inliers = 0;
  int matches = 0;
  int view = -1;  ///< view with the most inliers
};

struct Recognition {
  std::string name;        ///< object name, or "unknown"
  std::string best_guess;  ///< best-scoring database object (also when unknown)
  double score = 0;        ///< best guess's combined score, 0..1
  double histogram_similarity = 0;
  int inliers = 0;
  bool known = false;
  std::vector<Candidate> ranking;  ///< all objects, best first
  // For the debug view: the best guess's inlier matches (query pixel -> reference pixel).
  std::vector<cv::Point2f> query_points, reference_points;
  int query_features = 0;
};

/// Not thread-safe (owns the SIFT detector); one per thread.
class Recogniser {
 public:
  Recogniser(ObjectDatabase db, RecogniseParams p);
  ~Recogniser();
  Recogniser(Recogniser&&) noexcept;
  Recogniser& operator=(Recogniser&&) noexcept;

  /// Recognises the object in roi_bgr (pixels outside mask, if given, are ignored).
  /// view_elevation_rad: the angle the colour camera looks down at the object (upright
  /// cylinders are matched only against their views from about that elevation; without
  /// it, against all).
  Recognition recognise(const cv::Mat& roi_bgr, const cv::Mat& mask = {},
                        std::optional<double> view_elevation_rad = std::nullopt) const;
  const ObjectDatabase& database() const { return db_; }
  const RecogniseParams& params() const { return p_; }

 private:
  struct Impl;
  ObjectDatabase db_;
  RecogniseParams p_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace att::core::showing
