#include "core/showing/recogniser.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <cmath>

#include "core/showing/synthetic_colour.hpp"

namespace att::core::showing {
namespace {

const std::string kObjects = std::string(ATT_SOURCE_ROOT) + "/config/objects";
const std::vector<std::string> kNotInDatabase = {"detergent", "ketchup", "sponge"};

const ObjectDatabase& database() {
  static const ObjectDatabase db = ObjectDatabase::from_folder(kObjects, RecogniseParams{}, kNotInDatabase);
  return db;
}

cv::Mat texture(const std::string& name) {
  cv::Mat t = cv::imread(kObjects + "/" + name + ".png");
  EXPECT_FALSE(t.empty()) << name;
  return t;
}

TEST(ShowingRecogniser, DatabaseHasTheKnownObjectsOnly) {
  const auto& db = database();
  EXPECT_GE(db.objects().size(), 12u);
  for (const auto& m : db.objects()) {
    EXPECT_EQ(std::count(kNotInDatabase.begin(), kNotInDatabase.end(), m.name), 0) << m.name;
    EXPECT_GT(m.descriptors.rows, 50) << m.name;
    EXPECT_NEAR(cv::sum(m.histogram)[0], 1.0, 1e-3);
  }
}

struct ViewCase {
  int width_px;
  double angle_deg, skew, brightness;
};

TEST(ShowingRecogniser, IdentifiesEveryObjectFromWarpedViews) {
  const auto& db = database();
  Recogniser rec(db, RecogniseParams{});
  const ViewCase cases[] = {{80, 0, 0, 1.0}, {60, 15, 0.1, 0.7}, {100, -20, 0.2, 1.2}, {50, 5, 0.0, 0.85}};
  int total = 0, correct = 0, wrong = 0;
  for (const auto& m : db.objects()) {
    const cv::Mat tex = texture(m.name);
    unsigned seed = 1;
    for (const auto& c : cases) {
      synthetic::ViewParams v;
      v.width_px = c.width_px, v.angle_deg = c.angle_deg, v.skew = c.skew, v.brightness = c.brightness;
      v.seed = seed++;
      cv::Mat mask;
      const cv::Mat view = synthetic::make_view(tex, v, &mask);
      const Recognition r = rec.recognise(view, mask);
      ++total;
      if (r.known && r.name == m.name) ++correct;
      if (r.known && r.name != m.name) {
        ++wrong;
        ADD_FAILURE() << m.name << " seen as " << r.name << " (score " << r.score << ", view " << c.width_px << " px)";
      }
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(correct, total * 9 / 10) << correct << " of " << total;
}

TEST(ShowingRecogniser, ObjectsNotInTheDatabaseAreUnknown) {
  Recogniser rec(database(), RecogniseParams{});
  for (const auto& name : kNotInDatabase) {
    for (int width : {60, 90}) {
      synthetic::ViewParams v;
      v.width_px = width;
      v.angle_deg = 10;
      cv::Mat mask;
      const Recognition r = rec.recognise(synthetic::make_view(texture(name), v, &mask), mask);
      EXPECT_FALSE(r.known) << name << " taken for " << r.name << " score " << r.score << " inliers " << r.inliers;
      EXPECT_EQ(r.name, "unknown");
      EXPECT_FALSE(r.best_guess.empty());  // the best guess is still reported
    }
  }
}

TEST(ShowingRecogniser, SimilarColoursAreToldApartByFeatures) {
  Recogniser rec(database(), RecogniseParams{});
  // cornflakes, muesli and crackers share their orange-yellow histogram.
  for (const std::string name : {"cornflakes", "muesli", "crackers"}) {
    synthetic::ViewParams v;
    v.width_px = 70;
    cv::Mat mask;
    const Recognition r = rec.recognise(synthetic::make_view(texture(name), v, &mask), mask);
    EXPECT_EQ(r.name, name);
    ASSERT_GE(r.ranking.size(), 2u);
    EXPECT_GT(r.ranking[0].inliers, 2 * r.ranking[1].inliers + 1);
  }
}

TEST(ShowingRecogniser, DatabaseRoundTripsThroughTheFile) {
  const auto& db = database();
  const std::string path = (std::filesystem::temp_directory_path() / "att_showing_db_test.yml.gz").string();
  db.save(path);
  const ObjectDatabase back = ObjectDatabase::load(path);
  std::filesystem::remove(path);
  ASSERT_EQ(back.objects().size(), db.objects().size());
  for (std::size_t i = 0; i < db.objects().size(); ++i) {
    const auto &a = db.objects()[i], &b = back.objects()[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.points.size(), b.points.size());
    EXPECT_EQ(cv::norm(a.descriptors, b.descriptors, cv::NORM_INF), 0.0);
    EXPECT_LT(cv::norm(a.histogram, b.histogram, cv::NORM_INF), 1e-6);
  }
  // Same decision from the loaded database.
  synthetic::ViewParams v;
  cv::Mat mask;
  const cv::Mat view = synthetic::make_view(texture("coffee"), v, &mask);
  EXPECT_EQ(Recogniser(back, {}).recognise(view, mask).name, "coffee");
  EXPECT_THROW(ObjectDatabase::load("/nonexistent/objects.yml.gz"), std::runtime_error);
}

// The FLANN trees are randomised; they are seeded at construction (and the caller's
// cv::theRNG() is given back), so two recognisers give the same results whatever the
// generator's state was, and a recognition does not depend on what ran before it.
TEST(ShowingRecogniser, SeededTreesGiveTheSameResultsAndLeaveTheCallersGenerator) {
  const auto& db = database();
  cv::theRNG() = cv::RNG(12345);
  cv::RNG expected = cv::theRNG();
  Recogniser a(db, RecogniseParams{});
  EXPECT_EQ(cv::theRNG().next(), expected.next()) << "the caller's generator was changed";
  for (int i = 0; i < 1000; ++i) cv::theRNG().next();  // another state for the second build
  Recogniser b(db, RecogniseParams{});
  int compared = 0;
  for (const std::string name : {"cornflakes", "cola", "green_tea", "detergent", "ketchup"}) {
    synthetic::ViewParams v;
    v.width_px = 60, v.angle_deg = 10, v.skew = 0.1, v.brightness = 0.9, v.seed = 7;
    cv::Mat mask;
    const cv::Mat view = synthetic::make_view(texture(name), v, &mask);
    const Recognition ra = a.recognise(view, mask), rb = b.recognise(view, mask);
    ASSERT_EQ(ra.ranking.size(), rb.ranking.size());
    for (std::size_t i = 0; i < ra.ranking.size(); ++i) {
      EXPECT_EQ(ra.ranking[i].name, rb.ranking[i].name) << name;
      EXPECT_EQ(ra.ranking[i].inliers, rb.ranking[i].inliers) << name << " " << ra.ranking[i].name;
      EXPECT_EQ(ra.ranking[i].matches, rb.ranking[i].matches) << name << " " << ra.ranking[i].name;
      EXPECT_DOUBLE_EQ(ra.ranking[i].score, rb.ranking[i].score) << name << " " << ra.ranking[i].name;
      compared += ra.ranking[i].matches > 0;
    }
  }
  EXPECT_GT(compared, 5);  // features were matched, not only histograms compared
}

TEST(ShowingRecogniser, EmptyInputIsUnknown) {
  Recogniser rec(database(), RecogniseParams{});
  EXPECT_EQ(rec.recognise(cv::Mat()).name, "unknown");
  const cv::Mat grey(60, 60, CV_8UC3, cv::Scalar(120, 120, 120));
  EXPECT_FALSE(rec.recognise(grey).known);
}

}  // namespace
}  // namespace att::core::showing

namespace att::core::showing {
namespace {

// A label with one dark horizontal line in the middle row: seen from above, the line sags
// (lower in the middle column than at the edges) by about R sin(e).
TEST(ShowingCylinderViews, ElevatedViewsSagInTheMiddle) {
  cv::Mat tex(100, 314, CV_8UC3, cv::Scalar(220, 220, 220));
  cv::line(tex, {0, 50}, {313, 50}, cv::Scalar(40, 40, 40), 1);
  const double e = 30 * M_PI / 180, R = 314 / (2 * M_PI);
  const auto flat = cylinder_views(tex, 8, 0.0);
  const auto up = cylinder_views(tex, 8, e);
  ASSERT_EQ(up.size(), 8u);
  EXPECT_EQ(flat[0].rows, 100);
  EXPECT_NEAR(up[0].rows, 100 * std::cos(e) + R * std::sin(e), 1.0);
  auto darkest_row = [](const cv::Mat& v, int x) {
    int best = 0, lo = 256;
    for (int y = 0; y < v.rows; ++y) {
      const cv::Vec3b p = v.at<cv::Vec3b>(y, x);
      const int l = p[0] + p[1] + p[2];
      const bool inside = l > 0;  // rows outside the label are black
      if (inside && p[0] < lo) lo = p[0], best = y;
    }
    return best;
  };
  EXPECT_NEAR(darkest_row(flat[0], flat[0].cols / 2), 50, 1);
  EXPECT_NEAR(darkest_row(flat[0], 5), 50, 1);
  const int mid = darkest_row(up[0], up[0].cols / 2), edge = darkest_row(up[0], 8);
  EXPECT_NEAR(mid - edge, R * std::sin(e) * (1 - std::cos(std::asin(1 - 2 * 8.5 / up[0].cols))), 2.0);
  EXPECT_GT(mid - edge, 10);
}

// Every feature of a cylinder's views maps back onto its label, and the same label point
// seen in two overlapping views has about the same label position.
TEST(ShowingCylinderViews, FeaturesKnowTheirPlaceOnTheLabel) {
  const cv::Mat tex = cv::imread(kObjects + "/cola.png");
  ObjectDatabase db;
  db.add("cola", {tex}, RecogniseParams{}, true);
  const ObjectModel& m = db.objects().front();
  EXPECT_TRUE(m.cylinder);
  EXPECT_EQ(m.view_sizes.size(), 32u);  // 8 azimuths x 4 elevations
  ASSERT_EQ(m.label_points.size(), m.points.size());
  int near_pairs = 0;
  for (std::size_t i = 0; i < m.label_points.size(); ++i) {
    EXPECT_GE(m.label_points[i].x, -1.f);
    EXPECT_LE(m.label_points[i].x, tex.cols + 1.f);
    // (keypoints on the label's top and bottom edge lie a few pixels beyond it)
    EXPECT_GE(m.label_points[i].y, -0.06f * tex.rows);
    EXPECT_LE(m.label_points[i].y, 1.06f * tex.rows);
  }
  // Nearly identical descriptors (the same label point) in two side views 45 deg apart.
  int close = 0;
  for (int i = 0; i < m.descriptors.rows; ++i) {
    const std::size_t a = static_cast<std::size_t>(i);
    if (m.view[a] != 0) continue;
    double best = 1e9;
    std::size_t bj = 0;
    for (int j = 0; j < m.descriptors.rows; ++j) {
      const std::size_t b = static_cast<std::size_t>(j);
      if (m.view[b] != 1) continue;
      const double d = cv::norm(m.descriptors.row(i), m.descriptors.row(j));
      if (d < best) best = d, bj = b;
    }
    if (best > 150) continue;
    ++near_pairs;
    close += cv::norm(m.label_points[a] - m.label_points[bj]) < 12.0;
  }
  EXPECT_GE(close, 0.7 * near_pairs) << close << " of " << near_pairs;
  EXPECT_GT(near_pairs, 5);
}

// A can between two stored azimuths, seen from 20 deg above, 50 px wide: recognised with
// the elevation hint; a red can not in the database (ketchup) stays unknown.
TEST(ShowingCylinderViews, CanSeenFromAboveIsRecognisedAndUnknownCanIsNot) {
  static const ObjectDatabase db =
      ObjectDatabase::from_folder(kObjects, RecogniseParams{}, kNotInDatabase, {"cola", "lemonade", "chips"});
  Recogniser rec(db, RecogniseParams{});
  const double e = 20 * M_PI / 180;
  int correct = 0, wrong = 0, total = 0;
  for (const std::string name : {"lemonade", "chips", "cola"}) {
    const auto views = cylinder_views(texture(name), 16, e);
    for (int k = 1; k < 16; k += 4) {  // odd views: 22.5 deg off the stored ones
      cv::Mat v;
      const double s = 50.0 / views[static_cast<std::size_t>(k)].cols;
      cv::resize(views[static_cast<std::size_t>(k)], v, {}, s, s, cv::INTER_AREA);
      cv::Mat grey;
      cv::cvtColor(v, grey, cv::COLOR_BGR2GRAY);
      const Recognition r = rec.recognise(v, grey > 0, e);
      ++total;
      correct += r.name == name;
      wrong += r.known && r.name != name;
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GE(correct, total * 2 / 3) << correct << " of " << total;
  const auto ketchup = cylinder_views(texture("ketchup"), 8, e);
  for (const auto& kv : ketchup) {
    cv::Mat v, grey;
    cv::resize(kv, v, {}, 50.0 / kv.cols, 50.0 / kv.cols, cv::INTER_AREA);
    cv::cvtColor(v, grey, cv::COLOR_BGR2GRAY);
    const Recognition r = rec.recognise(v, grey > 0, e);
    EXPECT_FALSE(r.known) << r.name;
    EXPECT_FALSE(r.best_guess.empty());
  }
}

}  // namespace
}  // namespace att::core::showing
