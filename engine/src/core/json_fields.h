#pragma once
// Reading JSON documents field by field with the project's error conventions: every
// failure is a FormatError naming the file and the field path ("faces[2].frames[7].index").
// Header-only and private to the engine (nlohmann-json stays out of public headers); a
// layer that includes it links nlohmann_json itself.
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "persona/core/error.h"

namespace persona::detail {

struct JsonFields {
  const std::string& file;

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw FormatError(what, file, -1, field);
  }
  // j[key], or "missing" naming path + key.
  const nlohmann::json& at(const nlohmann::json& j, const char* key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) fail(path + key, "missing");
    return j.at(key);
  }
  double number(const nlohmann::json& j, const std::string& field) const {
    if (!j.is_number()) fail(field, "not a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(field, "not finite");
    return v;
  }
  int integer(const nlohmann::json& j, const std::string& field) const {
    if (!j.is_number_integer()) fail(field, "not a whole number");
    return j.get<int>();
  }
  std::string string(const nlohmann::json& j, const std::string& field) const {
    if (!j.is_string()) fail(field, "not a string");
    return j.get<std::string>();
  }
  // A "version" field: VersionError naming both versions when it is above `known` (what
  // this software reads), "must be at least 1" below 1.
  int version(const nlohmann::json& j, int known, const std::string& formatName) const {
    const int v = integer(j, "version");
    if (v > known)
      throw VersionError("written by a newer version (" + formatName + " format version " +
                             std::to_string(v) + ", this software reads up to " +
                             std::to_string(known) + ")",
                         file, -1, "version");
    if (v < 1) fail("version", "must be at least 1");
    return v;
  }
  std::vector<double> numbers(const nlohmann::json& j, const std::string& field) const {
    if (!j.is_array()) fail(field, "not a list");
    std::vector<double> out;
    out.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(number(j[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }
};

// Parses text as JSON; FormatError naming the file (with `what` before the parser's
// message) when it is not.
inline nlohmann::json parseJson(const std::string& text, const std::string& file,
                                const std::string& what = "not valid JSON") {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError(what + ": " + e.what(), file);
  }
}

}  // namespace persona::detail
