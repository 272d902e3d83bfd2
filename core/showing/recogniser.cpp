#include "core/showing/recogniser.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann/kdtree_index.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace att::core::showing {

namespace {

// Reference images are seen at a fraction of their size: the object in the colour camera
// is 20-120 px wide, the reference texture ~150-350 px. Extract at several scales so that
// coarse structure (text, logo, stripes) is represented at the scale it is seen.
constexpr double kReferenceScales[] = {0.7, 0.45, 0.3};
constexpr int kFeaturesPerScale = 200;
// Very small query regions are upsampled to at least this many pixels on their longer
// side (SIFT itself doubles the image for its first octave); large ones are shrunk to at
// most kMaxQueryArea pixels (the cost of SIFT grows with the area; the reference
// features are extracted at 0.3-0.7 of the reference size, i.e. ~60-250 px, so nothing
// is lost). An area cap, not a side cap: a tall narrow carton (55 x 150 px) keeps its
// resolution (a 128 px side cap shrank it to 48 x 128 and cost it most of its inliers).
constexpr int kMinQuerySide = 128;
constexpr double kMaxQueryArea = 128.0 * 128.0;
// Views per cylinder label (45 deg apart: the query is at most 22.5 deg off a view),
// each seen from these elevations (the robot's head camera looks down at a held object
// by 5-35 deg; a view at most 7.5 deg off leaves a can's label sag under 1.5 px at 0.5
// scale, where at 0 deg only a camera-high can fitted).
constexpr int kCylinderViews = 8;
constexpr double kCylinderElevationsDeg[] = {0.0, 15.0, 30.0, 45.0};

cv::Ptr<cv::SIFT> make_sift(int nfeatures, double contrast) {
  return cv::SIFT::create(nfeatures, 3, contrast, 10, 1.6, CV_32F);
}

// Leaves the KD-tree search visits per query descriptor (FLANN "checks"; approximate
// search: a true nearest neighbour can be missed).
constexpr int kSearchChecks = 48;

// k nearest reference descriptors of each query row (as cv::FlannBasedMatcher::knnMatch:
// L2 distances, nearest first, no entries for missing neighbours).
std::vector<std::vector<cv::DMatch>> knn_search(cvflann::KDTreeIndex<cvflann::L2<float>>& tree, const cv::Mat& query,
                                                int k) {
  std::vector<std::vector<cv::DMatch>> out(static_cast<std::size_t>(query.rows));
  if (query.empty() || k <= 0) return out;
  cv::Mat q = query.isContinuous() && query.type() == CV_32F ? query : cv::Mat();
  if (q.empty()) query.convertTo(q, CV_32F);
  cv::Mat idx(q.rows, k, CV_32S, cv::Scalar(-1)), dist(q.rows, k, CV_32F, cv::Scalar(0));
  const cvflann::Matrix<float> qm(q.ptr<float>(), static_cast<std::size_t>(q.rows), static_cast<std::size_t>(q.cols));
  cvflann::Matrix<int> im(idx.ptr<int>(), static_cast<std::size_t>(idx.rows), static_cast<std::size_t>(k));
  cvflann::Matrix<float> dm(dist.ptr<float>(), static_cast<std::size_t>(dist.rows), static_cast<std::size_t>(k));
  tree.knnSearch(qm, im, dm, k, cvflann::SearchParams(kSearchChecks));
  for (int i = 0; i < q.rows; ++i) {
    auto& row = out[static_cast<std::size_t>(i)];
    for (int j = 0; j < k; ++j) {
      const int t = idx.at<int>(i, j);
      if (t < 0) continue;
      row.emplace_back(i, t, 0, std::sqrt(std::max(0.f, dist.at<float>(i, j))));  // squared L2 -> L2
    }
  }
  return out;
}

bool is_image(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".ppm" || e == ".bmp";
}

}  // namespace

cv::Mat hs_histogram(const cv::Mat& bgr, const cv::Mat& mask_in, int hue_bins, int sat_bins) {
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  // Skin-coloured pixels are left out (query and references alike): the hand holding the
  // object covers part of it and lies within its depth (paper IV-1: the object occludes
  // the hand only partly). Skin: hue 4-30 deg, moderate saturation (reds, oranges and
  // yellows of print are far more saturated).
  cv::Mat skin, mask;
  cv::inRange(hsv, cv::Scalar(2, 40, 60), cv::Scalar(15, 170, 255), skin);
  if (mask_in.empty()) mask = ~skin; else cv::bitwise_and(mask_in, ~skin, mask);
  if (cv::countNonZero(mask) == 0) mask = mask_in;
  const int channels[] = {0, 1};
  const int sizes[] = {hue_bins, sat_bins};
  const float h_range[] = {0, 180}, s_range[] = {0, 256};
  const float* ranges[] = {h_range, s_range};
  cv::Mat hist;
  cv::calcHist(&hsv, 1, channels, mask, hist, 2, sizes, ranges, true, false);
  const double s = cv::sum(hist)[0];
  if (s > 0) hist /= s;
  return hist;
}

double histogram_similarity(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty() || a.size != b.size) return 0.0;
  return std::clamp(1.0 - cv::compareHist(a, b, cv::HISTCMP_BHATTACHARYYA), 0.0, 1.0);
}

std::vector<cv::Mat> cylinder_views(const cv::Mat& tex, int n, double elevation_rad) {
  std::vector<cv::Mat> out;
  if (tex.empty() || n <= 0) return out;
  const int W = tex.cols, H = tex.rows;
  const int wv = std::max(8, static_cast<int>(std::lround(W / M_PI)));
  // Seen from elevation e (camera above the object looking down), a label point at angle
  // a from the view direction and row v appears at row v cos e + R cos a sin e: the
  // label's horizontal lines sag in the middle (orthographic; R = W / 2 pi).
  const double R = W / (2 * M_PI);
  const double ce = std::cos(elevation_rad), se = std::sin(elevation_rad);
  const int hv = std::max(8, static_cast<int>(std::lround(H * ce + R * std::abs(se))));
  for (int k = 0; k < n; ++k) {
    const double phi0 = 2 * M_PI * k / n;
    cv::Mat mapx(hv, wv, CV_32F), mapy(hv, wv, CV_32F);
    std::vector<float> shade(static_cast<std::size_t>(wv));
    for (int x = 0; x < wv; ++x) {
      const double sx = std::clamp((x + 0.5) / wv * 2.0 - 1.0, -1.0, 1.0);  // -1 left .. 1 right
      const double a = std::asin(sx);
      double u = (phi0 + a) / (2 * M_PI);
      u -= std::floor(u);
      const double sag = R * std::cos(a) * se + (se < 0 ? -R * se : 0.0);
      for (int y = 0; y < hv; ++y) {
        const double v = (y + 0.5 - sag) / std::max(1e-6, ce) - 0.5;
        mapx.at<float>(y, x) = static_cast<float>(u * W - 0.5);
        mapy.at<float>(y, x) = v < -0.5 || v > H - 0.5 ? -1e4f : static_cast<float>(v);
      }
      shade[static_cast<std::size_t>(x)] = static_cast<float>(0.6 + 0.4 * std::sqrt(1.0 - sx * sx));
    }
    cv::Mat v;
    // Wrap around the circumference (x); outside the label (rows) black.
    cv::Mat tex3;
    cv::hconcat(std::vector<cv::Mat>{tex, tex, tex}, tex3);
    mapx += static_cast<float>(W);
    cv::remap(tex3, v, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
    for (int y = 0; y < hv; ++y)
      for (int x = 0; x < wv; ++x) {
        cv::Vec3b& p = v.at<cv::Vec3b>(y, x);
        for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>(p[c] * shade[static_cast<std::size_t>(x)]);
      }
    out.push_back(v);
  }
  return out;
}

void ObjectDatabase::add(const std::string& name, const std::vector<cv::Mat>& images_in, const RecogniseParams& p,
                         bool cylinder) {
  if (images_in.empty()) throw std::runtime_error("object '" + name + "' has no reference images");
  hue_bins = p.hue_bins;
  saturation_bins = p.saturation_bins;
  ObjectModel m;
  m.name = name;
  m.cylinder = cylinder;
  m.image_width = images_in.front().cols;
  m.image_height = images_in.front().rows;
  m.images = static_cast<int>(images_in.size());
  std::vector<cv::Mat> images;
  std::vector<int> source, azimuth;  // per view: input image; cylinder view index (-1: flat)
  for (std::size_t ii = 0; ii < images_in.size(); ++ii) {
    const cv::Mat& img = images_in[ii];
    if (!cylinder) {
      images.push_back(img);
      m.view_elevation_deg.push_back(0.f);
      source.push_back(static_cast<int>(ii));
      azimuth.push_back(-1);
      continue;
    }
    for (double e : kCylinderElevationsDeg) {
      int k = 0;
      for (auto& v : cylinder_views(img, kCylinderViews, e * M_PI / 180.0)) {
        images.push_back(v);
        m.view_elevation_deg.push_back(static_cast<float>(e));
        source.push_back(static_cast<int>(ii));
        azimuth.push_back(k++);
      }
    }
  }
  cv::Mat hist_sum;
  int hist_views = 0;
  auto sift = make_sift(kFeaturesPerScale, 0.03);
  std::vector<cv::Mat> descs;
  for (std::size_t vi = 0; vi < images.size(); ++vi) {
    const cv::Mat& img = images[vi];
    if (m.view_elevation_deg[vi] == 0.f) {  // the label's colours: the side views (no black border)
      cv::Mat h = hs_histogram(img, {}, hue_bins, saturation_bins);
      hist_sum = hist_sum.empty() ? h : hist_sum + h;
      ++hist_views;
    }
    cv::Mat grey;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    m.view_sizes.push_back(img.size());
    for (double s : kReferenceScales) {
      cv::Mat g;
      if (s == 1.0) g = grey; else cv::resize(grey, g, {}, s, s, cv::INTER_AREA);
      std::vector<cv::KeyPoint> kps;
      cv::Mat d;
      sift->detectAndCompute(g, {}, kps, d);
      for (const auto& k : kps) {
        const cv::Point2f pv(k.pt.x / static_cast<float>(s), k.pt.y / static_cast<float>(s));
        m.points.push_back(pv);
        m.view.push_back(static_cast<int>(vi));
        // Where on the object's surface the feature lies (its input image's pixels): a
        // cylinder view pixel maps back to the unrolled label (inverse of cylinder_views).
        const cv::Mat& src = images_in[static_cast<std::size_t>(source[vi])];
        cv::Point2f lp = pv;
        if (azimuth[vi] >= 0) {
          const double W = src.cols, R = W / (2 * M_PI), e = m.view_elevation_deg[vi] * M_PI / 180.0;
          const double sx = std::clamp(pv.x / img.cols * 2.0 - 1.0, -1.0, 1.0);
          const double a = std::asin(sx);
          double u = (2 * M_PI * azimuth[vi] / kCylinderViews + a) / (2 * M_PI);
          u -= std::floor(u);
          lp = cv::Point2f(static_cast<float>(u * W),
                           static_cast<float>((pv.y - R * std::cos(a) * std::sin(e)) / std::cos(e)));
        }
        // Different input images are different surfaces: offset them apart.
        lp.x += static_cast<float>(source[vi]) * 1e5f;
        m.label_points.push_back(lp);
      }
      if (!d.empty()) descs.push_back(d);
    }
  }
  m.histogram = hist_sum / static_cast<double>(std::max(1, hist_views));
  if (!descs.empty()) cv::vconcat(descs, m.descriptors);
  objects_.push_back(std::move(m));
}

ObjectDatabase ObjectDatabase::from_folder(const std::string& dir, const RecogniseParams& p,
                                           const std::vector<std::string>& exclude,
                                           const std::vector<std::string>& cylinders) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw std::runtime_error("not a directory: " + dir);
  std::vector<std::pair<std::string, std::vector<fs::path>>> sets;
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(dir)) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  for (const auto& e : entries) {
    if (fs::is_directory(e)) {
      std::vector<fs::path> files;
      for (const auto& f : fs::directory_iterator(e))
        if (is_image(f.path())) files.push_back(f.path());
      std::sort(files.begin(), files.end());
      if (!files.empty()) sets.emplace_back(e.filename().string(), files);
    } else if (is_image(e)) {
      sets.emplace_back(e.stem().string(), std::vector<fs::path>{1, e});
    }
  }
  ObjectDatabase db;
  db.hue_bins = p.hue_bins;
  db.saturation_bins = p.saturation_bins;
  for (const auto& [name, files] : sets) {
    if (std::find(exclude.begin(), exclude.end(), name) != exclude.end()) continue;
    std::vector<cv::Mat> imgs;
    for (const auto& f : files) {
      cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
      if (img.empty()) throw std::runtime_error("cannot read image " + f.string());
      imgs.push_back(img);
    }
    db.add(name, imgs, p, std::find(cylinders.begin(), cylinders.end(), name) != cylinders.end());
  }
  if (db.empty()) throw std::runtime_error("no reference images in " + dir);
  return db;
}

void ObjectDatabase::save(const std::string& path) const {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw std::runtime_error("cannot write object database " + path);
  fs << "format" << "attentiond-objects-3";
  fs << "hue_bins" << hue_bins << "saturation_bins" << saturation_bins;
  fs << "objects" << "[";
  for (const auto& m : objects_) {
    cv::Mat d8;
    m.descriptors.convertTo(d8, CV_8U);
    cv::Mat pts(static_cast<int>(m.points.size()), 5, CV_32F);
    for (int i = 0; i < pts.rows; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      pts.at<float>(i, 0) = m.points[k].x;
      pts.at<float>(i, 1) = m.points[k].y;
      pts.at<float>(i, 2) = static_cast<float>(m.view[k]);
      pts.at<float>(i, 3) = k < m.label_points.size() ? m.label_points[k].x : m.points[k].x;
      pts.at<float>(i, 4) = k < m.label_points.size() ? m.label_points[k].y : m.points[k].y;
    }
    cv::Mat sizes(static_cast<int>(m.view_sizes.size()), 3, CV_32S);
    for (int i = 0; i < sizes.rows; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      sizes.at<int>(i, 0) = m.view_sizes[k].width;
      sizes.at<int>(i, 1) = m.view_sizes[k].height;
      sizes.at<int>(i, 2) = k < m.view_elevation_deg.size() ? static_cast<int>(std::lround(m.view_elevation_deg[k])) : 0;
    }
    fs << "{" << "name" << m.name << "images" << m.images << "cylinder" << static_cast<int>(m.cylinder) << "width"
       << m.image_width << "height" << m.image_height << "histogram" << m.histogram << "view_sizes" << sizes
       << "points" << pts << "descriptors" << d8 << "}";
  }
  fs << "]";
}

ObjectDatabase ObjectDatabase::load(const std::string& path) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot read object database " + path + ": " + e.what());
  }
  if (!fs.isOpened()) throw std::runtime_error("cannot open object database " + path);
  const std::string format = static_cast<std::string>(fs["format"]);
  if (format != "attentiond-objects-1" && format != "attentiond-objects-2" && format != "attentiond-objects-3")
    throw std::runtime_error("not an attentiond object database: " + path);
  ObjectDatabase db;
  db.hue_bins = static_cast<int>(fs["hue_bins"]);
  db.saturation_bins = static_cast<int>(fs["saturation_bins"]);
  for (const auto& n : fs["objects"]) {
    ObjectModel m;
    m.name = static_cast<std::string>(n["name"]);
    m.images = static_cast<int>(n["images"]);
    m.image_width = static_cast<int>(n["width"]);
    m.image_height = static_cast<int>(n["height"]);
    n["histogram"] >> m.histogram;
    cv::Mat pts, d8;
    n["points"] >> pts;
    n["descriptors"] >> d8;
    for (int i = 0; i < pts.rows; ++i) {
      m.points.emplace_back(pts.at<float>(i, 0), pts.at<float>(i, 1));
      m.view.push_back(pts.cols >= 3 ? static_cast<int>(pts.at<float>(i, 2)) : 0);
      // Format 3: the feature's position on the object's surface; before: one surface per view.
      m.label_points.push_back(pts.cols >= 5 ? cv::Point2f(pts.at<float>(i, 3), pts.at<float>(i, 4))
                                             : cv::Point2f(m.points.back().x + 1e5f * static_cast<float>(m.view.back()),
                                                           m.points.back().y));
    }
    if (format != "attentiond-objects-1") {
      m.cylinder = static_cast<int>(n["cylinder"]) != 0;
      cv::Mat sizes;
      n["view_sizes"] >> sizes;
      for (int i = 0; i < sizes.rows; ++i) {
        m.view_sizes.emplace_back(sizes.at<int>(i, 0), sizes.at<int>(i, 1));
        m.view_elevation_deg.push_back(sizes.cols >= 3 ? static_cast<float>(sizes.at<int>(i, 2)) : 0.f);  // format 3
      }
    } else {
      m.view_sizes.emplace_back(m.image_width, m.image_height);  // format 1: one merged view
      m.view_elevation_deg.push_back(0.f);
    }
    for (int v : m.view)
      if (v < 0 || v >= static_cast<int>(m.view_sizes.size()))
        throw std::runtime_error("object database " + path + ": object '" + m.name + "' has a bad view index");
    d8.convertTo(m.descriptors, CV_32F);
    if (m.descriptors.rows != static_cast<int>(m.points.size()))
      throw std::runtime_error("object database " + path + ": object '" + m.name + "' is corrupt");
    db.objects_.push_back(std::move(m));
  }
  if (db.empty()) throw std::runtime_error("object database " + path + " has no objects");
  return db;
}

struct Recogniser::Impl {
  cv::Ptr<cv::SIFT> sift;
  // One KD-tree per view group, built once at load: a flat reference image is a group
  // of its own; a cylinder's views from one elevation (8 azimuths) are one group. Within
  // a group, a label point is seen in up to 4 overlapping views (and at 3 scales), so
  // the ratio test compares the nearest descriptor with the nearest one of a DIFFERENT
  // surface point (label_points), and each match is then verified per view (affine).
  //
  // Memory: the descriptors are held ONCE, in the database (ObjectModel::descriptors,
  // CV_32F). A group's rows are contiguous there (ObjectDatabase::add and load keep
  // the features in view order, views of one elevation together), so its matrix is a
  // view (rowRange) into that block, and the FLANN tree indexes it in place
  // (cvflann::KDTreeIndex keeps a pointer to the data; cv::FlannBasedMatcher kept a
  // merged copy and cv::flann::Index another clone: 3-4 float copies, 8.8 MB each for
  // the shipped database). A group whose rows are not contiguous (not produced by our
  // builder) gets its own copy.
  using Tree = cvflann::KDTreeIndex<cvflann::L2<float>>;
  struct Group {
    cv::Mat data;               // the group's descriptors (usually a view into the database)
    std::unique_ptr<Tree> tree;
    std::vector<int> rows;      // descriptor rows of the object in this group
    float elevation_deg = 0;
  };
  std::vector<std::vector<Group>> groups;
};

// The KD-trees are randomised (split dimension among the 5 of highest variance, shuffled
// point order) from OpenCV's per-thread cv::theRNG(). Seeded with a fixed value per tree
// (and the caller's generator restored), the trees, and so every recognition, are the
// same in every process and whatever ran before on the thread.
constexpr std::uint64_t kTreeSeed = 0x5eed0b1ec7ULL;

Recogniser::Recogniser(ObjectDatabase db, RecogniseParams p) : db_(std::move(db)), p_(p), impl_(new Impl) {
  impl_->sift = make_sift(p_.max_query_features, 0.02);
  const cv::RNG saved_rng = cv::theRNG();
  for (const auto& m : db_.objects()) {
    const int nv = std::max<int>(1, static_cast<int>(m.view_sizes.size()));
    // Group key: the view (flat) or the elevation (cylinder).
    std::vector<std::pair<float, int>> keys;  // (elevation, view or -1)
    std::vector<Impl::Group> gs;
    auto group_of = [&](int v) -> std::size_t {
      const float e = static_cast<std::size_t>(v) < m.view_elevation_deg.size() ? m.view_elevation_deg[static_cast<std::size_t>(v)] : 0.f;
      const std::pair<float, int> key = m.cylinder ? std::pair<float, int>(e, -1) : std::pair<float, int>(e, v);
      for (std::size_t k = 0; k < keys.size(); ++k)
        if (keys[k] == key) return k;
      keys.push_back(key);
      gs.emplace_back();
      gs.back().elevation_deg = e;
      return gs.size() - 1;
    };
    for (int i = 0; i < m.descriptors.rows; ++i) {
      const int v = std::clamp(i < static_cast<int>(m.view.size()) ? m.view[static_cast<std::size_t>(i)] : 0, 0, nv - 1);
      gs[group_of(v)].rows.push_back(i);
    }
    for (auto& g : gs) {
      if (g.rows.size() < 2 || m.descriptors.type() != CV_32F || !m.descriptors.isContinuous()) continue;
      const bool contiguous = g.rows.back() - g.rows.front() + 1 == static_cast<int>(g.rows.size());
      if (contiguous) {
        g.data = m.descriptors.rowRange(g.rows.front(), g.rows.back() + 1);  // no copy
      } else {
        g.data.create(static_cast<int>(g.rows.size()), m.descriptors.cols, CV_32F);
        for (std::size_t k = 0; k < g.rows.size(); ++k) m.descriptors.row(g.rows[k]).copyTo(g.data.row(static_cast<int>(k)));
      }
      const cvflann::Matrix<float> data(g.data.ptr<float>(), static_cast<std::size_t>(g.data.rows),
                                        static_cast<std::size_t>(g.data.cols));
      cv::theRNG() = cv::RNG(kTreeSeed);
      g.tree = std::make_unique<Impl::Tree>(data, cvflann::KDTreeIndexParams(4));
      g.tree->buildIndex();
    }
    impl_->groups.push_back(std::move(gs));
  }
  cv::theRNG() = saved_rng;
}
Recogniser::~Recogniser() = default;
Recogniser::Recogniser(Recogniser&&) noexcept = default;
Recogniser& Recogniser::operator=(Recogniser&&) noexcept = default;

Recognition Recogniser::recognise(const cv::Mat& roi, const cv::Mat& mask_in,
                                  std::optional<double> view_elevation_rad) const {
  Recognition r;
  r.name = "unknown";
  if (roi.empty() || db_.empty()) return r;
  const cv::Mat hist = hs_histogram(roi, mask_in, db_.hue_bins, db_.saturation_bins);
  // Upsample small regions (SIFT needs a few octaves of structure), shrink large ones
  // (bounded cost: the time of SIFT grows with the area).
  const int side = std::max(roi.cols, roi.rows);
  const double area = static_cast<double>(roi.cols) * roi.rows;
  double up = side < kMinQuerySide ? static_cast<double>(kMinQuerySide) / side : 1.0;
  if (area * up * up > kMaxQueryArea) up = std::sqrt(kMaxQueryArea / area);
  cv::Mat grey, mask;
  cv::cvtColor(roi, grey, cv::COLOR_BGR2GRAY);
  if (up != 1.0) {
    cv::resize(grey, grey, {}, up, up, up > 1.0 ? cv::INTER_LINEAR : cv::INTER_AREA);
    if (!mask_in.empty()) cv::resize(mask_in, mask, grey.size(), 0, 0, cv::INTER_NEAREST);
  } else {
    mask = mask_in;
  }
  const double roi_area = mask_in.empty() ? static_cast<double>(roi.cols) * roi.rows
                                          : std::max(1.0, static_cast<double>(cv::countNonZero(mask_in)));
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  impl_->sift->detectAndCompute(grey, mask, kps, desc);
  r.query_features = static_cast<int>(kps.size());

  struct Best {
    std::vector<cv::Point2f> q, ref;
  };
  std::vector<Best> inlier_sets(db_.objects().size());
  // Histogram first; features are matched only against the objects whose colours are
  // plausible (the best max_feature_candidates by histogram), which bounds the cost
  // for large databases. Similar-coloured objects all stay in.
  std::vector<double> hs(db_.objects().size());
  for (std::size_t oi = 0; oi < hs.size(); ++oi) hs[oi] = histogram_similarity(hist, db_.objects()[oi].histogram);
  std::vector<double> sorted_hs = hs;
  std::sort(sorted_hs.begin(), sorted_hs.end(), std::greater<>());
  const std::size_t k_feat = std::min<std::size_t>(sorted_hs.size(), static_cast<std::size_t>(std::max(1, p_.max_feature_candidates)));
  const double hs_cut = sorted_hs.empty() ? 0.0 : sorted_hs[k_feat - 1];
  for (std::size_t oi = 0; oi < db_.objects().size(); ++oi) {
    const ObjectModel& m = db_.objects()[oi];
    Candidate c;
    c.name = m.name;
    c.histogram_similarity = hs[oi];
    if (desc.rows >= 2 && m.descriptors.rows >= 2 && hs[oi] >= hs_cut) {
      // Cylinders with an elevation hint: only the group seen from the nearest elevation.
      float nearest_e = 0;
      if (m.cylinder && view_elevation_rad) {
        double best_d = 1e9;
        for (const auto& g : impl_->groups[oi]) {
          const double d = std::abs(g.elevation_deg - *view_elevation_rad * 180.0 / M_PI);
          if (d < best_d) best_d = d, nearest_e = g.elevation_deg;
        }
      }
      // Matches per view: (query point, view point) after the label-aware ratio test.
      std::vector<std::vector<cv::Point2f>> vq(m.view_sizes.size() + 1), vref(m.view_sizes.size() + 1);
      const float label_r = 0.04f * static_cast<float>(std::max(m.image_width, m.image_height));
      for (const auto& g : impl_->groups[oi]) {
        if (!g.tree) continue;
        if (m.cylinder && view_elevation_rad && g.elevation_deg != nearest_e) continue;
        const int kk = std::min<int>(m.cylinder ? 10 : 2, static_cast<int>(g.rows.size()));
        std::vector<std::vector<cv::DMatch>> knn = knn_search(*g.tree, desc, kk);
        for (const auto& nn : knn) {
          if (nn.size() < 2) continue;
          const std::size_t r0 = static_cast<std::size_t>(g.rows[static_cast<std::size_t>(nn[0].trainIdx)]);
          const cv::Point2f l0 = r0 < m.label_points.size() ? m.label_points[r0] : m.points[r0];
          auto same_point = [&](const cv::DMatch& d) {
            const std::size_t r = static_cast<std::size_t>(g.rows[static_cast<std::size_t>(d.trainIdx)]);
            return r < m.label_points.size() && cv::norm(m.label_points[r] - l0) <= label_r;
          };
          // The nearest descriptor of another surface point (none among the k: unique).
          float second = -1;
          for (std::size_t j = 1; j < nn.size(); ++j)
            if (!same_point(nn[j])) {
              second = nn[j].distance;
              break;
            }
          if (second < 0 && !m.cylinder) second = nn[1].distance;
          if (second >= 0 && nn[0].distance >= p_.ratio_test * second) continue;
          const cv::Point2f& qp = kps[static_cast<std::size_t>(nn[0].queryIdx)].pt;
          const cv::Point2f q(qp.x / static_cast<float>(up), qp.y / static_cast<float>(up));
          // The match in every view that sees this surface point (the closest per view).
          std::vector<int> used;
          for (std::size_t j = 0; j < nn.size(); ++j) {
            if (j > 0 && (!same_point(nn[j]) || (second >= 0 && nn[j].distance >= p_.ratio_test * second))) continue;
            const std::size_t r = static_cast<std::size_t>(g.rows[static_cast<std::size_t>(nn[j].trainIdx)]);
            const int v = std::clamp(m.view[r], 0, static_cast<int>(m.view_sizes.size()) - 1);
            if (std::find(used.begin(), used.end(), v) != used.end()) continue;
            used.push_back(v);
            vq[static_cast<std::size_t>(v)].push_back(q);
            vref[static_cast<std::size_t>(v)].push_back(m.points[r]);
          }
        }
      }
      for (std::size_t vi = 0; vi < vq.size(); ++vi) {
        const std::vector<cv::Point2f>& q = vq[vi];
        const std::vector<cv::Point2f>& ref = vref[vi];
        c.matches = std::max(c.matches, static_cast<int>(q.size()));
        if (q.size() < 4) continue;
        // Affine model (6 DOF), not a homography: the object is held roughly facing the
        // camera and small in the image; with a few matches a homography fits wrong
        // matches too easily and is ill-conditioned for the right ones.
        std::vector<unsigned char> inl;
        const cv::Mat A = cv::estimateAffine2D(ref, q, inl, cv::RANSAC, p_.ransac_reprojection_px, 500, 0.995, 10);
        if (A.empty() || cv::determinant(A(cv::Rect(0, 0, 2, 2))) <= 1e-6) continue;  // flips or collapses
        // A plausible view: the reference outline maps to a region whose area is comparable
        // with the object region's (random fits of a few wrong matches map it to slivers or
        // to something far larger than the object).
        const cv::Size vs = vi < m.view_sizes.size() ? m.view_sizes[vi] : cv::Size(m.image_width, m.image_height);
        std::vector<cv::Point2f> corners = {{0, 0}, {static_cast<float>(vs.width), 0},
                                            {static_cast<float>(vs.width), static_cast<float>(vs.height)},
                                            {0, static_cast<float>(vs.height)}},
                                 proj;
        cv::transform(corners, proj, A);
        const double area_ratio = cv::contourArea(proj) / roi_area;
        if (area_ratio < p_.min_view_area_ratio || area_ratio > p_.max_view_area_ratio)
          continue;
        // Inliers counted once per query point and once per reference point.
        std::vector<cv::Point2f> iq, iref;
        std::set<std::pair<int, int>> seen_q, seen_r;
        for (std::size_t i = 0; i < inl.size(); ++i) {
          if (!inl[i]) continue;
          if (!seen_q.insert({cvRound(q[i].x * 4), cvRound(q[i].y * 4)}).second) continue;
          if (!seen_r.insert({cvRound(ref[i].x * 4), cvRound(ref[i].y * 4)}).second) continue;
          iq.push_back(q[i]), iref.push_back(ref[i]);
        }
        if (static_cast<int>(iq.size()) > c.inliers) {
          c.inliers = static_cast<int>(iq.size());
          c.view = static_cast<int>(vi);
          inlier_sets[oi].q = std::move(iq);
          inlier_sets[oi].ref = std::move(iref);
        }
      }
    }
    const double f = c.inliers / (c.inliers + p_.inlier_saturation);
    c.score = p_.histogram_weight * c.histogram_similarity + (1.0 - p_.histogram_weight) * f;
    r.ranking.push_back(c);
  }
  std::vector<std::size_t> order(r.ranking.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return r.ranking[a].score > r.ranking[b].score; });
  std::vector<Candidate> ranked;
  for (std::size_t i : order) ranked.push_back(r.ranking[i]);
  const std::size_t best_i = order.front();
  r.ranking = std::move(ranked);
  const Candidate& best = r.ranking.front();
  r.best_guess = best.name;
  r.score = best.score;
  r.histogram_similarity = best.histogram_similarity;
  r.inliers = best.inliers;
  r.query_points = inlier_sets[best_i].q;
  r.reference_points = inlier_sets[best_i].ref;
  const int second_inliers = r.ranking.size() > 1 ? r.ranking[1].inliers : 0;
  r.known = best.inliers >= p_.min_inliers && best.histogram_similarity >= p_.min_histogram_similarity &&
            best.score >= p_.accept_score && best.inliers >= p_.inlier_margin * second_inliers;
  if (r.known) r.name = best.name;
  return r;
}

}  // namespace att::core::showing
