#include "core/showing/recogniser.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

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

TEST(ShowingRecogniser, EmptyInputIsUnknown) {
  Recogniser rec(database(), RecogniseParams{});
  EXPECT_EQ(rec.recognise(cv::Mat()).name, "unknown");
  const cv::Mat grey(60, 60, CV_8UC3, cv::Scalar(120, 120, 120));
  EXPECT_FALSE(rec.recognise(grey).known);
}

}  // namespace
}  // namespace att::core::showing
