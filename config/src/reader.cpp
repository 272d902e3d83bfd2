#include "config/src/reader.hpp"

#include <cmath>
#include <sstream>

namespace att::config {

void SchemaLog::add(KeyDoc d) {
  if (!seen_.insert(d.key).second) return;
  keys_.push_back(std::move(d));
}

Reader::Reader(YAML::Node node, std::string file, std::string prefix, SchemaLog* log)
    : node_(std::move(node)), file_(std::move(file)), prefix_(std::move(prefix)), log_(log),
      used_(std::make_shared<std::set<std::string>>()) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) fail("", "expected a map");
  if (node_ && node_.IsMap()) {
    // a key that is no plain name (null, a list, an anchor alone: `{&x: 1}`) would make
    // yaml-cpp throw a BadConversion without the file name below (found by fuzz_scenario)
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (!it->first.IsScalar()) {
        throw ConfigError(config::where(file_, it->first) + ": " + (prefix_.empty() ? "" : "in '" + prefix_ + "': ") +
                          "a key must be a plain name");
      }
    }
  }
}

std::string where(const std::string& file, const YAML::Node& node) {
  std::ostringstream s;
  s << file;
  if (node && node.Mark().line >= 0) s << ":" << node.Mark().line + 1;
  return s.str();
}

std::string Reader::where(const std::string& key) const {
  if (!key.empty() && node_ && node_.IsMap()) {
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (it->first.as<std::string>() == key) return config::where(file_, it->first);
    }
  }
  return config::where(file_, node_);
}

void Reader::fail(const std::string& key, const std::string& what) const {
  const std::string k = key.empty() ? (prefix_.empty() ? std::string("<top>") : prefix_) : path(key);
  throw ConfigError(where(key) + ": key '" + k + "': " + what);
}

bool Reader::has(const std::string& key) const { return node_ && node_.IsMap() && node_[key]; }

YAML::Node Reader::value(const std::string& key) {
  used_->insert(key);
  if (!node_ || !node_.IsMap()) return YAML::Node();
  return node_[key];
}

void Reader::record(KeyDoc d) const {
  if (log_) log_->add(std::move(d));
}

static std::string num_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double Reader::get_double(const std::string& key, double def, double min, double max, const std::string& unit,
                          const std::string& description) {
  record({path(key), "float", unit, num_text(def), "[" + num_text(min) + ", " + num_text(max) + "]", description});
  YAML::Node v = value(key);
  if (!v || v.IsNull()) return def;
  double x = 0;
  if (!v.IsScalar() || !YAML::convert<double>::decode(v, x) || !std::isfinite(x)) {
    fail(key, "expected a number" + (unit.empty() ? std::string() : " (" + unit + ")"));
  }
  if (x < min || x > max) fail(key, "value " + num_text(x) + " out of range [" + num_text(min) + ", " + num_text(max) + "]");
  return x;
}

void Reader::get_interval(const Bound& lo, const Bound& hi, const std::string& unit, bool strict) {
  lo.value = get_double(lo.key, lo.value, lo.min, lo.max, unit, lo.description);
  hi.value = get_double(hi.key, hi.value, hi.min, hi.max, unit, hi.description);
  if (strict ? hi.value <= lo.value : hi.value < lo.value) {
    fail(hi.key, std::string(strict ? "must be above " : "must be >= ") + lo.key);
  }
}

int Reader::get_int(const std::string& key, int def, int min, int max, const std::string& unit,
                    const std::string& description) {
  record({path(key), "int", unit, std::to_string(def), "[" + std::to_string(min) + ", " + std::to_string(max) + "]",
          description});
  YAML::Node v = value(key);
  if (!v || v.IsNull()) return def;
  long long x = 0;
  if (!v.IsScalar() || !YAML::convert<long long>::decode(v, x)) fail(key, "expected an integer");
  if (x < min || x > max) fail(key, "value " + std::to_string(x) + " out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return static_cast<int>(x);
}

bool Reader::get_bool(const std::string& key, bool def, const std::string& description) {
  record({path(key), "bool", "", def ? "true" : "false", "", description});
  YAML::Node v = value(key);
  if (!v || v.IsNull()) return def;
  bool b = false;
  if (!v.IsScalar() || !YAML::convert<bool>::decode(v, b)) fail(key, "expected true or false");
  return b;
}

std::string Reader::get_string(const std::string& key, const std::string& def, const std::string& description,
                               const std::vector<std::string>& allowed) {
  std::string range;
  for (const auto& a : allowed) range += (range.empty() ? "" : "|") + a;
  record({path(key), "string", "", def, range, description});
  YAML::Node v = value(key);
  if (!v || v.IsNull()) return def;
  if (!v.IsScalar()) fail(key, "expected a string");
  std::string s = v.Scalar();
  if (!allowed.empty()) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == s;
    if (!ok) fail(key, "'" + s + "' is not one of " + range);
  }
  return s;
}

std::vector<double> Reader::get_doubles(const std::string& key, const std::vector<double>& def, std::size_t len,
                                        const std::string& unit, const std::string& description) {
  std::string d = "[";
  for (std::size_t i = 0; i < def.size(); ++i) d += (i ? ", " : "") + num_text(def[i]);
  d += "]";
  record({path(key), "list", unit, d, len ? std::to_string(len) + " numbers" : "numbers", description});
  YAML::Node v = value(key);
  if (!v || v.IsNull()) return def;
  if (!v.IsSequence()) fail(key, "expected a list of numbers");
  if (len && v.size() != len) fail(key, "expected " + std::to_string(len) + " numbers, got " + std::to_string(v.size()));
  std::vector<double> out;
  for (const auto& e : v) {
    double x = 0;
    if (!e.IsScalar() || !YAML::convert<double>::decode(e, x) || !std::isfinite(x)) fail(key, "expected numbers only");
    out.push_back(x);
  }
  return out;
}

Reader Reader::child(const std::string& key, const std::string& description) {
  record({path(key), "map", "", "", "", description});
  YAML::Node v = value(key);
  Reader r(v && !v.IsNull() ? v : YAML::Node(), file_, path(key), log_);
  return r;
}

YAML::Node Reader::raw(const std::string& key, const std::string& type, const std::string& description) {
  record({path(key), type, "", "", "", description});
  return value(key);
}

void Reader::finish() const {
  if (!node_ || !node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string k = it->first.as<std::string>();
    if (!used_->count(k)) {
      throw ConfigError(config::where(file_, it->first) + ": key '" + path(k) + "': unknown key");
    }
  }
}

YAML::Node load_yaml_file(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

}  // namespace att::config
