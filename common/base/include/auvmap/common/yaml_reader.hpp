#pragma once
/// \file
/// The one strict YAML reader of scenarios, vehicle files and fleet files:
/// a mapping is read through a Section, which records every key read;
/// Done() turns any other key into an error that names it and lists the
/// known ones, a key given twice in one mapping is an error (yaml-cpp would
/// keep the first silently), numbers must be finite, and every message
/// names the field's full path, the value and the rule
/// (`hosts[2].kind = vm: must be netns or ssh`).

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"
#include "auvmap/common/frames.hpp"

namespace auvmap::yaml {

using internal::FormatNumber;

inline std::string Vec(const Vector3& v) { return "[" + FormatNumber(v[0]) + ", " + FormatNumber(v[1]) + ", " + FormatNumber(v[2]) + "]"; }

[[noreturn]] inline void Fail(const std::string& path, const std::string& value, const std::string& rule) {
  throw InputError(path + " = " + value + ": " + rule);
}

inline void Require(bool ok, const std::string& path, double value, const std::string& rule) {
  if (!ok) Fail(path, FormatNumber(value), rule);
}

// A YAML mapping read strictly: every key read is recorded; Done() turns
// any other key into an error that lists the known ones.
class Section {
 public:
  /// `what` names the document in messages about its top level.
  Section(YAML::Node node, std::string path, std::string what = "scenario")
      : node_(std::move(node)), path_(std::move(path)), what_(std::move(what)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) throw InputError(Label() + ": must be a mapping");
    // YAML forbids a key twice in one mapping; yaml-cpp keeps the first
    // silently, which would hide an edit, so it is an error here.
    if (node_ && node_.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : node_) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : Text(kv.first);
        if (!seen.insert(key).second) throw InputError(P(key) + ": duplicate key");
      }
    }
  }
  const std::string& path() const { return path_; }
  std::string P(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  bool Has(const std::string& key) {
    known_.insert(key);
    return node_ && node_.IsMap() && node_[key] && !node_[key].IsNull();
  }
  double Number(const std::string& key, double def) {
    if (!Has(key)) return def;
    return ParseNumber(node_[key], P(key));
  }
  /// A number that must be > 0.
  double Positive(const std::string& key, double def) {
    const double v = Number(key, def);
    Require(v > 0.0, P(key), v, "must be > 0");
    return v;
  }
  /// A number that must be >= 0.
  double NonNegative(const std::string& key, double def) {
    const double v = Number(key, def);
    Require(v >= 0.0, P(key), v, "must be >= 0");
    return v;
  }
  int Integer(const std::string& key, int def) {
    if (!Has(key)) return def;
    const double v = ParseNumber(node_[key], P(key));
    if (v != std::floor(v) || std::abs(v) > 2e9) Fail(P(key), FormatNumber(v), "must be an integer");
    return static_cast<int>(v);
  }
  std::uint64_t Unsigned(const std::string& key, std::uint64_t def) {
    if (!Has(key)) return def;
    const YAML::Node n = node_[key];
    const std::string text = n.IsScalar() ? n.Scalar() : Text(n);
    if (!n.IsScalar() || text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
      Fail(P(key), text, "must be a non-negative integer");
    try {
      return n.as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      Fail(P(key), text, "must be a non-negative integer");
    }
  }
  bool Boolean(const std::string& key, bool def) {
    if (!Has(key)) return def;
    try {
      return node_[key].as<bool>();
    } catch (const YAML::Exception&) {
      Fail(P(key), Text(node_[key]), "must be true or false");
    }
  }
  /// A string that must be given.
  std::string RequiredString(const std::string& key) {
    if (!Has(key)) Fail(P(key), "(missing)", "is required");
    return String(key, "");
  }
  std::string String(const std::string& key, const std::string& def) {
    if (!Has(key)) return def;
    if (!node_[key].IsScalar()) Fail(P(key), Text(node_[key]), "must be a string");
    return node_[key].as<std::string>();
  }
  /// A list of strings.
  std::vector<std::string> Strings(const std::string& key) {
    known_.insert(key);
    const YAML::Node n = node_[key];
    if (!n.IsSequence()) Fail(P(key), Text(n), "must be a list of names");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (!n[i].IsScalar()) Fail(P(key) + "[" + std::to_string(i) + "]", Text(n[i]), "must be a name");
      out.push_back(n[i].Scalar());
    }
    return out;
  }
  Vector3 Vec3(const std::string& key, const Vector3& def) {
    if (!Has(key)) return def;
    const YAML::Node n = node_[key];
    if (!n.IsSequence() || n.size() != 3) Fail(P(key), Text(n), "must be a list of 3 numbers");
    Vector3 v;
    for (std::size_t i = 0; i < 3; ++i) v[static_cast<int>(i)] = ParseNumber(n[i], P(key) + "[" + std::to_string(i) + "]");
    return v;
  }
  Section Sub(const std::string& key) {
    known_.insert(key);
    return Section(node_ && node_.IsMap() ? node_[key] : YAML::Node(), P(key), what_);
  }
  std::vector<YAML::Node> List(const std::string& key) {
    std::vector<YAML::Node> out;
    if (!Has(key)) return out;
    if (!node_[key].IsSequence()) Fail(P(key), Text(node_[key]), "must be a list");
    for (const auto& n : node_[key]) out.push_back(n);
    return out;
  }
  void Done() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar()) throw InputError(what_ + ": " + Text(kv.first) + ": a key must be a name");
      const std::string key = kv.first.as<std::string>();
      if (known_.count(key)) continue;
      std::string list;
      for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
      throw InputError(P(key) + ": unknown key (known here: " + list + ")");
    }
  }

  static std::string Text(const YAML::Node& n) {
    if (n.IsScalar()) return n.Scalar();
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }

  /// A finite plain number, or InputError naming `path`.
  static double ParseNumber(const YAML::Node& n, const std::string& path) {
    if (!n.IsScalar()) Fail(path, Text(n), "must be a number");
    const std::string& s = n.Scalar();
    // yaml-cpp reads ".nan" and ".inf"; only finite plain numbers pass.
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(path, s, "must be a number");
    }
    if (!std::isfinite(v)) Fail(path, s, "must be a finite number");
    return v;
  }

 private:
  std::string Label() const { return path_.empty() ? what_ : path_; }

  YAML::Node node_;
  std::string path_;
  std::string what_;
  std::set<std::string> known_;
};

/// Parses YAML text; `origin` names it in the error.
inline YAML::Node LoadYaml(const std::string& text, const std::string& origin) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(origin + ": not valid YAML: " + e.what());
  }
}

}  // namespace auvmap::yaml
