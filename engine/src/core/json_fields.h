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
  // Checks j["format"] == format and returns j["version"]: FormatError "not a <what> file"
  // for another format, VersionError for a version above maxVersion, FormatError below 1.
  int formatVersion(const nlohmann::json& j, const char* format, int maxVersion,
                    const std::string& what) const {
    if (!j.is_object() || !j.contains("format") || j["format"] != format)
      fail("format", "not a " + what + " file (expected format \"" + format + "\")");
    const int version = integer(at(j, "version", ""), "version");
    if (version > maxVersion)
      throw VersionError(what + " written by a newer version of Persona Studio (format version " +
                             std::to_string(version) + "; this software reads up to " +
                             std::to_string(maxVersion) + ")",
                         file, -1, "version");
    if (version < 1) fail("version", "invalid format version " + std::to_string(version));
    return version;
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
