#include "core/showing/recogniser.hpp"

#include <algorithm>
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
// side (SIFT itself doubles the image for its first octave).
constexpr int kMinQuerySide = 128;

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

void ObjectDatabase::add(const std::string& name, const std::vector<cv::Mat>& images, const RecogniseParams& p) {
  if (images.empty()) throw std::runtime_error("object '" + name + "' has no reference images");
  hue_bins = p.hue_bins;
  saturation_bins = p.saturation_bins;
  ObjectModel m;
  m.name = name;
  m.image_width = images.front().cols;
  m.image_height = images.front().rows;
  cv::Mat hist_sum;
  auto sift = make_sift(kFeaturesPerScale, 0.03);
  std::vector<cv::Mat> descs;
  for (const cv::Mat& img : images) {
    cv::Mat h = hs_histogram(img, {}, hue_bins, saturation_bins);
    hist_sum = hist_sum.empty() ? h : hist_sum + h;
    cv::Mat grey;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    for (double s : kReferenceScales) {
      cv::Mat g;
      if (s == 1.0) g = grey; else cv::resize(grey, g, {}, s, s, cv::INTER_AREA);
      std::vector<cv::KeyPoint> kps;
      cv::Mat d;
      sift->detectAndCompute(g, {}, kps, d);
      for (const auto& k : kps) m.points.emplace_back(k.pt.x / static_cast<float>(s), k.pt.y / static_cast<float>(s));
      if (!d.empty()) descs.push_back(d);
    }
    ++m.images;
  }
  m.histogram = hist_sum / static_cast<double>(images.size());
  if (!descs.empty()) cv::vconcat(descs, m.descriptors);
  objects_.push_back(std::move(m));
}

ObjectDatabase ObjectDatabase::from_folder(const std::string& dir, const RecogniseParams& p,
                                           const std::vector<std::string>& exclude) {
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
    db.add(name, imgs, p);
  }
  if (db.empty()) throw std::runtime_error("no reference images in " + dir);
  return db;
}

void ObjectDatabase::save(const std::string& path) const {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw std::runtime_error("cannot write object database " + path);
  fs << "format" << "attentiond-objects-1";
  fs << "hue_bins" << hue_bins << "saturation_bins" << saturation_bins;
  fs << "objects" << "[";
  for (const auto& m : objects_) {
    cv::Mat d8;
    m.descriptors.convertTo(d8, CV_8U);
    cv::Mat pts(static_cast<int>(m.points.size()), 2, CV_32F);
    for (int i = 0; i < pts.rows; ++i) {
      pts.at<float>(i, 0) = m.points[static_cast<std::size_t>(i)].x;
      pts.at<float>(i, 1) = m.points[static_cast<std::size_t>(i)].y;
    }
    fs << "{" << "name" << m.name << "images" << m.images << "width" << m.image_width << "height"
       << m.image_height << "histogram" << m.histogram << "points" << pts << "descriptors" << d8 << "}";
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
  if (static_cast<std::string>(fs["format"]) != "attentiond-objects-1")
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
    for (int i = 0; i < pts.rows; ++i) m.points.emplace_back(pts.at<float>(i, 0), pts.at<float>(i, 1));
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
  // One KD-tree index per object (built once): the ratio test and the homography are
  // per object, so that similar objects do not mask each other's matches.
  std::vector<cv::Ptr<cv::FlannBasedMatcher>> matchers;
};

Recogniser::Recogniser(ObjectDatabase db, RecogniseParams p) : db_(std::move(db)), p_(p), impl_(new Impl) {
  impl_->sift = make_sift(p_.max_query_features, 0.02);
  for (const auto& m : db_.objects()) {
    auto fm = cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::KDTreeIndexParams>(4),
                                                 cv::makePtr<cv::flann::SearchParams>(48));
    if (m.descriptors.rows >= 2) {
      fm->add(std::vector<cv::Mat>{m.descriptors});
      fm->train();
    }
    impl_->matchers.push_back(fm);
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
  // Upsample small regions: SIFT needs a few octaves of structure.
  const double up = std::max(1.0, static_cast<double>(kMinQuerySide) / std::max(roi.cols, roi.rows));
  cv::Mat grey, mask;
  cv::cvtColor(roi, grey, cv::COLOR_BGR2GRAY);
  if (up > 1.0) {
    cv::resize(grey, grey, {}, up, up, cv::INTER_LINEAR);
    if (!mask_in.empty()) cv::resize(mask_in, mask, grey.size(), 0, 0, cv::INTER_NEAREST);
  } else {
    mask = mask_in;
  }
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
      std::vector<std::vector<cv::DMatch>> knn;
      impl_->matchers[oi]->knnMatch(desc, knn, 2);
      std::vector<cv::Point2f> q, ref;
      for (const auto& k : knn) {
        if (k.size() < 2 || k[0].distance >= p_.ratio_test * k[1].distance) continue;
        const cv::Point2f& qp = kps[static_cast<std::size_t>(k[0].queryIdx)].pt;
        q.emplace_back(qp.x / static_cast<float>(up), qp.y / static_cast<float>(up));
        ref.push_back(m.points[static_cast<std::size_t>(k[0].trainIdx)]);
      }
      c.matches = static_cast<int>(q.size());
      if (q.size() >= 4) {
        std::vector<unsigned char> inl;
        const cv::Mat H = cv::findHomography(ref, q, cv::RANSAC, p_.ransac_reprojection_px, inl, 500, 0.995);
        // A homography that flips or collapses the reference is not a view of it.
        if (!H.empty() && cv::determinant(H(cv::Rect(0, 0, 2, 2))) > 1e-6) {
          for (std::size_t i = 0; i < inl.size(); ++i)
            if (inl[i]) inlier_sets[oi].q.push_back(q[i]), inlier_sets[oi].ref.push_back(ref[i]);
          c.inliers = static_cast<int>(inlier_sets[oi].q.size());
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
