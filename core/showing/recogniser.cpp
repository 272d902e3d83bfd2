#include "core/showing/recogniser.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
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
// most kMaxQuerySide (the cost of SIFT grows with the area; the reference features are
// extracted at 0.3-0.7 of the reference size, i.e. ~60-250 px, so nothing is lost).
constexpr int kMinQuerySide = 128;
constexpr int kMaxQuerySide = 120;
// Views per cylinder label (45 deg apart: the query is at most 22.5 deg off a view).
constexpr int kCylinderViews = 8;

cv::Ptr<cv::SIFT> make_sift(int nfeatures, double contrast) {
  return cv::SIFT::create(nfeatures, 3, contrast, 10, 1.6, CV_32F);
}

bool is_image(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".ppm" || e == ".bmp";
}

}  // namespace

cv::Mat hs_histogram(const cv::Mat& bgr, const cv::Mat& mask, int hue_bins, int sat_bins) {
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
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

std::vector<cv::Mat> cylinder_views(const cv::Mat& tex, int n) {
  std::vector<cv::Mat> out;
  if (tex.empty() || n <= 0) return out;
  const int W = tex.cols, H = tex.rows;
  const int wv = std::max(8, static_cast<int>(std::lround(W / M_PI)));
  for (int k = 0; k < n; ++k) {
    const double phi0 = 2 * M_PI * k / n;
    cv::Mat mapx(H, wv, CV_32F), mapy(H, wv, CV_32F);
    std::vector<float> shade(static_cast<std::size_t>(wv));
    for (int x = 0; x < wv; ++x) {
      const double sx = std::clamp((x + 0.5) / wv * 2.0 - 1.0, -1.0, 1.0);  // -1 left .. 1 right
      const double a = std::asin(sx);
      double u = (phi0 + a) / (2 * M_PI);
      u -= std::floor(u);
      for (int y = 0; y < H; ++y) mapx.at<float>(y, x) = static_cast<float>(u * W - 0.5), mapy.at<float>(y, x) = static_cast<float>(y);
      shade[static_cast<std::size_t>(x)] = static_cast<float>(0.6 + 0.4 * std::sqrt(1.0 - sx * sx));
    }
    cv::Mat v;
    cv::remap(tex, v, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_WRAP);
    for (int y = 0; y < H; ++y)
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
  for (const cv::Mat& img : images_in) {
    if (!cylinder) {
      images.push_back(img);
      continue;
    }
    for (auto& v : cylinder_views(img, kCylinderViews)) images.push_back(v);
  }
  cv::Mat hist_sum;
  auto sift = make_sift(kFeaturesPerScale, 0.03);
  std::vector<cv::Mat> descs;
  for (std::size_t vi = 0; vi < images.size(); ++vi) {
    const cv::Mat& img = images[vi];
    cv::Mat h = hs_histogram(img, {}, hue_bins, saturation_bins);
    hist_sum = hist_sum.empty() ? h : hist_sum + h;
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
        m.points.emplace_back(k.pt.x / static_cast<float>(s), k.pt.y / static_cast<float>(s));
        m.view.push_back(static_cast<int>(vi));
      }
      if (!d.empty()) descs.push_back(d);
    }
  }
  m.histogram = hist_sum / static_cast<double>(images.size());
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
  fs << "format" << "attentiond-objects-2";
  fs << "hue_bins" << hue_bins << "saturation_bins" << saturation_bins;
  fs << "objects" << "[";
  for (const auto& m : objects_) {
    cv::Mat d8;
    m.descriptors.convertTo(d8, CV_8U);
    cv::Mat pts(static_cast<int>(m.points.size()), 3, CV_32F);
    for (int i = 0; i < pts.rows; ++i) {
      pts.at<float>(i, 0) = m.points[static_cast<std::size_t>(i)].x;
      pts.at<float>(i, 1) = m.points[static_cast<std::size_t>(i)].y;
      pts.at<float>(i, 2) = static_cast<float>(m.view[static_cast<std::size_t>(i)]);
    }
    cv::Mat sizes(static_cast<int>(m.view_sizes.size()), 2, CV_32S);
    for (int i = 0; i < sizes.rows; ++i) {
      sizes.at<int>(i, 0) = m.view_sizes[static_cast<std::size_t>(i)].width;
      sizes.at<int>(i, 1) = m.view_sizes[static_cast<std::size_t>(i)].height;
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
  if (format != "attentiond-objects-1" && format != "attentiond-objects-2")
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
    }
    if (format == "attentiond-objects-2") {
      m.cylinder = static_cast<int>(n["cylinder"]) != 0;
      cv::Mat sizes;
      n["view_sizes"] >> sizes;
      for (int i = 0; i < sizes.rows; ++i) m.view_sizes.emplace_back(sizes.at<int>(i, 0), sizes.at<int>(i, 1));
    } else {
      m.view_sizes.emplace_back(m.image_width, m.image_height);  // format 1: one merged view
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
  // One KD-tree index per object view, built once at load: the ratio test and the
  // homography are per view, so that similar objects and overlapping views of one
  // object (cylinders) do not mask each other's matches.
  struct View {
    cv::Ptr<cv::FlannBasedMatcher> matcher;
    std::vector<int> rows;  // descriptor rows of the object in this view
  };
  std::vector<std::vector<View>> views;
};

Recogniser::Recogniser(ObjectDatabase db, RecogniseParams p) : db_(std::move(db)), p_(p), impl_(new Impl) {
  impl_->sift = make_sift(p_.max_query_features, 0.02);
  for (const auto& m : db_.objects()) {
    const int nv = std::max<int>(1, static_cast<int>(m.view_sizes.size()));
    std::vector<Impl::View> vs(static_cast<std::size_t>(nv));
    for (int i = 0; i < m.descriptors.rows; ++i) {
      const int v = i < static_cast<int>(m.view.size()) ? m.view[static_cast<std::size_t>(i)] : 0;
      vs[static_cast<std::size_t>(std::clamp(v, 0, nv - 1))].rows.push_back(i);
    }
    for (auto& v : vs) {
      v.matcher = cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::KDTreeIndexParams>(4),
                                                     cv::makePtr<cv::flann::SearchParams>(48));
      if (v.rows.size() >= 2) {
        cv::Mat d(static_cast<int>(v.rows.size()), m.descriptors.cols, CV_32F);
        for (std::size_t k = 0; k < v.rows.size(); ++k) m.descriptors.row(v.rows[k]).copyTo(d.row(static_cast<int>(k)));
        v.matcher->add(std::vector<cv::Mat>{d});
        v.matcher->train();
      }
    }
    impl_->views.push_back(std::move(vs));
  }
}
Recogniser::~Recogniser() = default;
Recogniser::Recogniser(Recogniser&&) noexcept = default;
Recogniser& Recogniser::operator=(Recogniser&&) noexcept = default;

Recognition Recogniser::recognise(const cv::Mat& roi, const cv::Mat& mask_in) const {
  Recognition r;
  r.name = "unknown";
  if (roi.empty() || db_.empty()) return r;
  const cv::Mat hist = hs_histogram(roi, mask_in, db_.hue_bins, db_.saturation_bins);
  // Upsample small regions (SIFT needs a few octaves of structure), shrink large ones
  // (bounded cost: the time of SIFT grows with the area).
  const int side = std::max(roi.cols, roi.rows);
  const double up = side < kMinQuerySide   ? static_cast<double>(kMinQuerySide) / side
                    : side > kMaxQuerySide ? static_cast<double>(kMaxQuerySide) / side
                                           : 1.0;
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
      const auto& views = impl_->views[oi];
      for (std::size_t vi = 0; vi < views.size(); ++vi) {
        const auto& view = views[vi];
        if (view.rows.size() < 2) continue;
        std::vector<std::vector<cv::DMatch>> knn;
        view.matcher->knnMatch(desc, knn, 2);
        std::vector<cv::Point2f> q, ref;
        for (const auto& k : knn) {
          if (k.size() < 2 || k[0].distance >= p_.ratio_test * k[1].distance) continue;
          const cv::Point2f& qp = kps[static_cast<std::size_t>(k[0].queryIdx)].pt;
          q.emplace_back(qp.x / static_cast<float>(up), qp.y / static_cast<float>(up));
          ref.push_back(m.points[static_cast<std::size_t>(view.rows[static_cast<std::size_t>(k[0].trainIdx)])]);
        }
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
