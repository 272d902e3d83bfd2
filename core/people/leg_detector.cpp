#include "core/people/leg_detector.hpp"

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace att::core::people {

// The OpenCV forest, plus a flat copy of its trees for inference: OpenCV's getVotes()
// allocates and dispatches per sample and costs ~10x more than walking the nodes here.
// Walking them gives exactly OpenCV's votes (checked by a test): ordered splits go left
// when x <= c (the other way if the split is inversed); leaves carry the class label.
//
// Or a gradient-boosted tree ensemble (binary, leg vs not), trained offline by
// tools/train/legs_gbm.py (scikit-learn's HistGradientBoostingClassifier) and stored as
// flat node arrays in an OpenCV FileStorage map `leg_gbm`: P(leg) = sigmoid(baseline +
// sum of the reached leaves' values); a node goes left when x <= threshold (double, as
// scikit-learn compares). Missing values cannot occur (every feature is finite).
class LegClassifier {
 public:
  struct Gbm {
    std::vector<int> feature, left, right;  ///< feature < 0: leaf
    std::vector<double> threshold, value;
    std::vector<int> roots;
    double baseline = 0.0;
  };
  explicit LegClassifier(Gbm g) : gbm(std::move(g)), is_gbm(true) {
    const auto n = gbm.feature.size();
    if (gbm.left.size() != n || gbm.right.size() != n || gbm.threshold.size() != n || gbm.value.size() != n ||
        gbm.roots.empty())
      throw std::runtime_error("leg model: leg_gbm node arrays of different lengths or no trees");
    for (std::size_t i = 0; i < n; ++i) {
      if (gbm.feature[i] >= kLegFeatureCount) throw std::runtime_error("leg model: leg_gbm feature index out of range");
      if (gbm.feature[i] >= 0 && (gbm.left[i] <= static_cast<int>(i) || gbm.right[i] <= static_cast<int>(i) ||
                                  gbm.left[i] >= static_cast<int>(n) || gbm.right[i] >= static_cast<int>(n)))
        throw std::runtime_error("leg model: leg_gbm child index out of range");
    }
    for (int r : gbm.roots)
      if (r < 0 || r >= static_cast<int>(n)) throw std::runtime_error("leg model: leg_gbm root index out of range");
  }
  explicit LegClassifier(cv::Ptr<cv::ml::RTrees> m) : model(std::move(m)) {
    const auto& nodes = model->getNodes();
    const auto& splits = model->getSplits();
    flat.reserve(nodes.size());
    for (const auto& n : nodes) {
      FlatNode f;
      f.value = static_cast<float>(n.value);
      if (n.split >= 0) {
        const auto& sp = splits[static_cast<std::size_t>(n.split)];
        f.var = sp.varIdx;
        f.threshold = sp.c;
        f.left = sp.inversed ? n.right : n.left;
        f.right = sp.inversed ? n.left : n.right;
      }
      flat.push_back(f);
    }
    roots = model->getRoots();
    for (const auto& f : flat)
      if (f.var >= kLegFeatureCount || (f.var >= 0 && (f.left < 0 || f.right < 0)))
        throw std::runtime_error("leg model: unsupported tree structure");
  }
  /// Fractions of trees voting kLeg and kTwoLegs.
  LegVotes vote(const LegFeatures& x) const {
    if (is_gbm) {
      double raw = gbm.baseline;
      for (int r : gbm.roots) {
        auto i = static_cast<std::size_t>(r);
        while (gbm.feature[i] >= 0)
          i = static_cast<std::size_t>(static_cast<double>(x[static_cast<std::size_t>(gbm.feature[i])]) <=
                                               gbm.threshold[i]
                                           ? gbm.left[i]
                                           : gbm.right[i]);
        raw += gbm.value[i];
      }
      return {1.0 / (1.0 + std::exp(-raw)), 0.0};
    }
    int leg = 0, two = 0;
    for (int r : roots) {
      int i = r;
      while (flat[static_cast<std::size_t>(i)].var >= 0) {
        const FlatNode& n = flat[static_cast<std::size_t>(i)];
        i = x[static_cast<std::size_t>(n.var)] <= n.threshold ? n.left : n.right;
      }
      const float v = flat[static_cast<std::size_t>(i)].value;
      leg += v == 1.f ? 1 : 0;
      two += v == 2.f ? 1 : 0;
    }
    if (roots.empty()) return {};
    const double n = static_cast<double>(roots.size());
    return {static_cast<double>(leg) / n, static_cast<double>(two) / n};
  }
  bool two_leg_class() const {
    if (is_gbm) return false;
    for (const auto& f : flat)
      if (f.var < 0 && f.value == 2.f) return true;
    return false;
  }

  struct FlatNode {
    int var = -1;  ///< -1 = leaf
    float threshold = 0.f;
    int left = -1, right = -1;
    float value = 0.f;
  };
  cv::Ptr<cv::ml::RTrees> model;
  std::vector<FlatNode> flat;
  std::vector<int> roots;
  Gbm gbm;
  bool is_gbm = false;
};

void opencv_votes(const LegClassifier& m, const std::vector<LegCandidate>& c, std::vector<double>& out) {
  out.assign(c.size(), 0.0);
  if (c.empty()) return;
  if (m.is_gbm) throw std::invalid_argument("opencv_votes: a boosted (leg_gbm) model is not an OpenCV model");
  cv::Mat samples(static_cast<int>(c.size()), kLegFeatureCount, CV_32F);
  for (std::size_t i = 0; i < c.size(); ++i) {
    float* row = samples.ptr<float>(static_cast<int>(i));
    for (int k = 0; k < kLegFeatureCount; ++k) row[k] = c[i].features[static_cast<std::size_t>(k)];
  }
  cv::Mat votes;
  m.model->getVotes(samples, votes, 0);
  // votes: row 0 = class labels, then one row per sample with the vote count per class.
  int leg_col = -1;
  for (int k = 0; k < votes.cols; ++k)
    if (votes.at<int>(0, k) == 1) leg_col = k;
  if (leg_col < 0) return;
  for (std::size_t i = 0; i < c.size(); ++i) {
    int total = 0;
    for (int k = 0; k < votes.cols; ++k) total += votes.at<int>(static_cast<int>(i) + 1, k);
    out[i] = total > 0 ? static_cast<double>(votes.at<int>(static_cast<int>(i) + 1, leg_col)) / total : 0.0;
  }
}

void extract_leg_candidates(const LegDetectorParams& p, const hal::LaserScan& scan, std::vector<LegCandidate>& out) {
  out.clear();
  thread_local ScanPoints pts;
  thread_local std::vector<Segment> segs;
  scan_to_reference_points(scan, pts, p.max_range_m);
  segment_points(pts, p.segment_jump_m, segs);
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment s = segs[i];
    if (static_cast<int>(s.size()) < p.min_points) continue;
    if ((pts.xy[s.end - 1] - pts.xy[s.begin]).norm() > p.max_width_m) continue;
    const SegmentDescription d = describe_segment(pts, segs, i);
    out.push_back({d.centroid_m, d.width_m, d.features});
  }
}

LegDetector::LegDetector(LegDetectorParams p, const std::string& model_path)
    : params_(p), model_(load_leg_model(model_path)) {}

LegDetector::LegDetector(LegDetectorParams p, std::shared_ptr<const LegClassifier> model)
    : params_(p), model_(std::move(model)) {
  if (!model_) throw std::invalid_argument("LegDetector: null model");
}

LegDetector::~LegDetector() = default;

void LegDetector::score(const std::vector<LegCandidate>& c, std::vector<double>& out) const {
  out.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) out[i] = model_->vote(c[i].features).person();
}

void LegDetector::votes(const std::vector<LegCandidate>& c, std::vector<LegVotes>& out) const {
  out.resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) out[i] = model_->vote(c[i].features);
}

bool LegDetector::has_two_leg_class() const { return model_->two_leg_class(); }

Detections LegDetector::detect(const hal::LaserScan& scan) const {
  // extract_leg_candidates + score + threshold in one pass, without the candidate copies.
  thread_local ScanPoints pts;
  thread_local std::vector<Segment> segs;
  scan_to_reference_points(scan, pts, params_.max_range_m);
  segment_points(pts, params_.segment_jump_m, segs);
  Detections out;
  const Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * (params_.position_sigma_m * params_.position_sigma_m);
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment s = segs[i];
    if (static_cast<int>(s.size()) < params_.min_points) continue;
    if ((pts.xy[s.end - 1] - pts.xy[s.begin]).norm() > params_.max_width_m) continue;
    const SegmentDescription desc = describe_segment(pts, segs, i);
    const LegVotes v = model_->vote(desc.features);
    if (v.person() < params_.confidence_threshold) continue;
    Detection d;
    d.kind = Detection::Kind::kLeg;
    d.position_m = desc.centroid_m;
    d.covariance_m2 = cov;
    d.confidence = v.person();
    d.width_m = desc.width_m;
    d.two_leg_segment = v.is_two_legs();
    out.push_back(d);
  }
  return out;
}

std::shared_ptr<const LegClassifier> train_leg_model(const std::vector<LegFeatures>& features,
                                                     const std::vector<int>& labels, const LegTrainParams& tp) {
  if (features.size() != labels.size() || features.empty())
    throw std::invalid_argument("train_leg_model: need equally many (non-zero) feature rows and labels");
  std::size_t pos = 0, two = 0;
  for (int l : labels) {
    pos += l == kLeg || l == kTwoLegs ? 1 : 0;
    two += l == kTwoLegs ? 1 : 0;
  }
  if (pos == 0 || pos == labels.size()) throw std::invalid_argument("train_leg_model: both classes are needed");

  cv::Mat x(static_cast<int>(features.size()), kLegFeatureCount, CV_32F);
  cv::Mat y(static_cast<int>(labels.size()), 1, CV_32S);
  for (std::size_t i = 0; i < features.size(); ++i) {
    for (int k = 0; k < kLegFeatureCount; ++k)
      x.at<float>(static_cast<int>(i), k) = features[i][static_cast<std::size_t>(k)];
    y.at<int>(static_cast<int>(i)) = labels[i] == kLeg ? kLeg : labels[i] == kTwoLegs ? kTwoLegs : kNotLeg;
  }
  cv::theRNG().state = tp.seed;  // RTrees draws bootstrap samples and split variables from it
  cv::setRNGSeed(static_cast<int>(tp.seed));
  auto rt = cv::ml::RTrees::create();
  rt->setMaxDepth(tp.max_depth);
  rt->setMinSampleCount(tp.min_sample_count);
  rt->setRegressionAccuracy(0.f);
  rt->setUseSurrogates(false);
  rt->setMaxCategories(two ? 3 : 2);
  rt->setCVFolds(0);
  rt->setCalculateVarImportance(false);
  rt->setActiveVarCount(tp.active_vars);
  rt->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, tp.trees, 0.0));
  cv::Mat priors(1, two ? 3 : 2, CV_32F);
  priors.at<float>(0) = 1.f;
  priors.at<float>(1) = static_cast<float>(tp.positive_weight);
  if (two) priors.at<float>(2) = static_cast<float>(tp.two_leg_weight);
  rt->setPriors(priors);
  cv::Mat var_type(kLegFeatureCount + 1, 1, CV_8U, cv::Scalar(cv::ml::VAR_ORDERED));
  var_type.at<unsigned char>(kLegFeatureCount) = cv::ml::VAR_CATEGORICAL;
  auto data = cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y, cv::noArray(), cv::noArray(), cv::noArray(), var_type);
  if (!rt->train(data)) throw std::runtime_error("train_leg_model: OpenCV RTrees training failed");
  return std::make_shared<const LegClassifier>(rt);
}

void save_leg_model(const LegClassifier& model, const std::string& path) {
  if (model.is_gbm) throw std::runtime_error("cannot write leg model '" + path + "': boosted models are written by tools/train/legs_gbm.py");
  try {
    model.model->save(path);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write leg model '" + path + "': " + e.what());
  }
}

std::shared_ptr<const LegClassifier> load_leg_model(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error("cannot read leg model '" + path + "': no such file (build it with `attention-train legs`)");
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    const cv::FileNode g = fs.isOpened() ? fs["leg_gbm"] : cv::FileNode();
    if (!g.empty()) {
      if (static_cast<int>(g["feature_count"]) != kLegFeatureCount ||
          static_cast<int>(g["feature_version"]) != kLegFeatureVersion)
        throw std::runtime_error("leg model '" + path + "' expects " + std::to_string(static_cast<int>(g["feature_count"])) +
                                 " features of version " + std::to_string(static_cast<int>(g["feature_version"])) +
                                 ", this build computes " + std::to_string(kLegFeatureCount) + " of version " +
                                 std::to_string(kLegFeatureVersion) + " (retrain with tools/train/legs_gbm.py)");
      LegClassifier::Gbm gb;
      g["baseline"] >> gb.baseline;
      g["feature"] >> gb.feature;
      g["left"] >> gb.left;
      g["right"] >> gb.right;
      g["threshold"] >> gb.threshold;
      g["value"] >> gb.value;
      g["roots"] >> gb.roots;
      return std::make_shared<const LegClassifier>(std::move(gb));
    }
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot read leg model '" + path + "': " + e.err);
  } catch (const std::runtime_error& e) {
    const std::string w = e.what();
    throw std::runtime_error(w.rfind("leg model", 0) == 0 || w.rfind("cannot", 0) == 0 ? w : "cannot read leg model '" + path + "': " + w);
  }
  cv::Ptr<cv::ml::RTrees> m;
  try {
    m = cv::Algorithm::load<cv::ml::RTrees>(path);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot read leg model '" + path + "': " + e.err);
  }
  if (!m || m->empty() || !m->isTrained())
    throw std::runtime_error("cannot read leg model '" + path + "': missing, empty or not an OpenCV RTrees model");
  if (m->getVarCount() != kLegFeatureCount)
    throw std::runtime_error("leg model '" + path + "' expects " + std::to_string(m->getVarCount()) +
                             " features, this build computes " + std::to_string(kLegFeatureCount) +
                             " (retrain with `attention-train legs`)");
  return std::make_shared<const LegClassifier>(m);
}

}  // namespace att::core::people
