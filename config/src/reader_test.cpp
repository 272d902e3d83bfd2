#include "config/src/reader.hpp"

#include <gtest/gtest.h>

using att::config::ConfigError;
using att::config::Reader;

static Reader make(const std::string& text) { return Reader(YAML::Load(text), "test.yaml"); }

TEST(Reader, DefaultsWhenAbsent) {
  auto r = make("{}");
  EXPECT_DOUBLE_EQ(r.get_double("gate_m", 0.75, 0, 5, "m", "gate"), 0.75);
  EXPECT_EQ(r.get_int("n", 3, 0, 10, "", "n"), 3);
  r.finish();
}

TEST(Reader, UnknownKeyNamesFileLineAndKey) {
  auto r = make("a: 1\n\nbogus: 2\n");
  r.get_double("a", 0, 0, 5, "", "a");
  try {
    r.finish();
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "test.yaml:3: key 'bogus': unknown key");
  }
}

TEST(Reader, AKeyThatIsNoNameIsAConfigErrorWithItsLine) {
  // found by fuzz_scenario: a key that is null or a list used to escape as yaml-cpp's
  // BadConversion, which does not name the file
  for (const char* text : {"a: 1\nb: {[1]: 2}\n", "a: 1\n[1, 2]: 3\n", "? \n: 4\n", "b: {? : 1}\n"}) {
    try {
      YAML::Node doc = YAML::Load(text);
      Reader r(doc, "test.yaml");
      for (auto it = doc.begin(); it != doc.end(); ++it) {
        if (it->second.IsMap()) (void)r.child("b", "b");
      }
      r.finish();
      FAIL() << "no error for " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("test.yaml:"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("a key must be a plain name"), std::string::npos) << e.what();
    }
  }
}

TEST(Reader, OutOfRangeAndWrongType) {
  auto r = make("tracker:\n  gate_m: 9\n  name: [1]\n");
  auto t = r.child("tracker", "tracker");
  EXPECT_THROW(t.get_double("gate_m", 1, 0, 5, "m", "gate"), ConfigError);
  try {
    t.get_string("name", "x", "name");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml:3: key 'tracker.name'"), std::string::npos) << e.what();
  }
}

TEST(Reader, ChildUnknownKeysAreCaught) {
  auto r = make("tracker:\n  gate_m: 1\n  typo_m: 2\n");
  auto t = r.child("tracker", "tracker");
  t.get_double("gate_m", 1, 0, 5, "m", "gate");
  r.finish();
  EXPECT_THROW(t.finish(), ConfigError);
}

TEST(Reader, SchemaLogRecordsDeclarations) {
  att::config::SchemaLog log;
  Reader r(YAML::Load("{}"), "x.yaml", "", &log);
  r.get_double("a_m", 1.5, 0, 2, "m", "the a");
  ASSERT_EQ(log.keys().size(), 1u);
  EXPECT_EQ(log.keys()[0].key, "a_m");
  EXPECT_EQ(log.keys()[0].default_text, "1.5");
}

TEST(Reader, IntervalReadsBothBoundsAndNamesTheUpperOneWhenReversed) {
  double lo = 0.1, hi = 0.9;
  auto ok = make("{lo_m: 0.2, hi_m: 0.4}");
  ok.get_interval({"lo_m", lo, 0, 1, "lower"}, {"hi_m", hi, 0, 1, "upper"}, "m");
  EXPECT_DOUBLE_EQ(lo, 0.2);
  EXPECT_DOUBLE_EQ(hi, 0.4);

  auto equal = make("{lo_m: 0.4, hi_m: 0.4}");
  EXPECT_NO_THROW(equal.get_interval({"lo_m", lo, 0, 1, "lower"}, {"hi_m", hi, 0, 1, "upper"}, "m"));
  try {
    equal.get_interval({"lo_m", lo, 0, 1, "lower"}, {"hi_m", hi, 0, 1, "upper"}, "m", /*strict=*/true);
    FAIL() << "equal bounds accepted as a strict interval";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "test.yaml:1: key 'hi_m': must be above lo_m");
  }

  auto reversed = make("{lo_m: 0.5,\n hi_m: 0.3}");
  try {
    reversed.get_interval({"lo_m", lo, 0, 1, "lower"}, {"hi_m", hi, 0, 1, "upper"}, "m");
    FAIL() << "reversed bounds accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "test.yaml:2: key 'hi_m': must be >= lo_m");
  }
}
