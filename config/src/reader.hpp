#pragma once
// Config as a schema. A Reader walks one YAML map; every get_*() declares a key with
// its type, range, unit, default and a one-line description, reads it, and marks it
// used. finish() then rejects any key in the file that nobody declared. Errors name
// file, line and the dotted key: "attentiond.yaml:12: key 'tracker.gate_m': ...".
//
// Every declaration is also recorded in a SchemaLog (if one is attached), which is how
// `attentiond --print-schema` and docs/config.md stay in step with the code.
#include <yaml-cpp/yaml.h>

#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace att::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct KeyDoc {
  std::string key;          ///< dotted path
  std::string type;         ///< "float", "int", "bool", "string", "map", "list"
  std::string unit;         ///< "m", "rad", "Hz", "" ...
  std::string default_text;
  std::string range_text;
  std::string description;
};

class SchemaLog {
 public:
  void add(KeyDoc d);
  const std::vector<KeyDoc>& keys() const { return keys_; }

 private:
  std::vector<KeyDoc> keys_;
  std::set<std::string> seen_;
};

class Reader {
 public:
  /// node must be a map or null (null = all defaults).
  Reader(YAML::Node node, std::string file, std::string prefix = {}, SchemaLog* log = nullptr);

  double get_double(const std::string& key, double def, double min, double max,
                    const std::string& unit, const std::string& description);
  int get_int(const std::string& key, int def, int min, int max, const std::string& unit,
              const std::string& description);
  bool get_bool(const std::string& key, bool def, const std::string& description);
  std::string get_string(const std::string& key, const std::string& def, const std::string& description,
                         const std::vector<std::string>& allowed = {});
  /// A list of numbers of fixed length (e.g. xyz). len 0 = any length.
  std::vector<double> get_doubles(const std::string& key, const std::vector<double>& def, std::size_t len,
                                  const std::string& unit, const std::string& description);
  /// One bound of an interval for get_interval(): key, the value (default in, result
  /// out), its allowed range and description. The unit is shared by both bounds.
  struct Bound {
    std::string key;
    double& value;
    double min, max;
    std::string description;
  };
  /// Reads the two bounds of an interval (e.g. min_width_m, max_width_m) with
  /// get_double() and fails on hi's key unless lo < hi (strict) or lo <= hi.
  void get_interval(const Bound& lo, const Bound& hi, const std::string& unit, bool strict = false);
  bool has(const std::string& key) const;
  /// Sub-map; a missing key gives an all-defaults Reader. The child shares the
  /// used-key bookkeeping: call finish() on the child too.
  Reader child(const std::string& key, const std::string& description);
  /// Raw node of a key (marks it used); for lists of maps (targets, people...).
  YAML::Node raw(const std::string& key, const std::string& type, const std::string& description);
  /// Throws ConfigError for the first key present in the map that was never read.
  void finish() const;

  const std::string& file() const { return file_; }
  std::string path(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  /// "file:line" for a key (or for this map if key is empty).
  std::string where(const std::string& key = {}) const;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  SchemaLog* log() const { return log_; }
  const YAML::Node& node() const { return node_; }

 private:
  YAML::Node value(const std::string& key);
  void record(KeyDoc d) const;

  YAML::Node node_;
  std::string file_;
  std::string prefix_;
  SchemaLog* log_;
  std::shared_ptr<std::set<std::string>> used_;
};

/// Parse a YAML file; syntax errors become ConfigError with file:line.
YAML::Node load_yaml_file(const std::string& path);

/// "file:line" of a node from load_yaml_file.
std::string where(const std::string& file, const YAML::Node& node);

}  // namespace att::config
