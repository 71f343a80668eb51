#pragma once
// Reading JSON documents field by field with the project's error conventions: every
// failure is a FormatError naming the file and the field path ("faces[2].frames[7].index").
// Header-only and private to the engine (nlohmann-json stays out of public headers); a
// layer that includes it links nlohmann_json itself.
#include <climits>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "persona/core/error.h"
#include "persona/core/landmarks.h"

namespace persona::detail {

// v as an int when it is a whole number within [lo, hi]; nothing for 2.5, 3e9, NaN. The one
// place a number read from a file becomes an integer (JSON fields, CSV columns), so that no
// reader truncates or wraps (2^32 + 1 read as 1, 1e12 as -2147483648).
inline std::optional<int> wholeInt(double v, int lo = INT_MIN, int hi = INT_MAX) {
  if (!std::isfinite(v) || v != std::floor(v) || v < lo || v > hi) return std::nullopt;
  return static_cast<int>(v);
}
// "a whole number in [lo, hi]" for messages, with the open ends left out.
inline std::string wholeRange(int lo, int hi) {
  if (lo == INT_MIN && hi == INT_MAX) return "a whole number of at most 10 digits";
  if (hi == INT_MAX) return "a whole number >= " + std::to_string(lo);
  return "a whole number in " + std::to_string(lo) + ".." + std::to_string(hi);
}

struct JsonFields {
  const std::string& file;

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw FormatError(what, file, -1, field);
  }
  // j[key], or "missing" naming path + key.
  const nlohmann::json& at(const nlohmann::json& j, const char* key,
                           const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) fail(path + key, "missing");
    return j.at(key);
  }
  double number(const nlohmann::json& j, const std::string& field) const {
    if (!j.is_number()) fail(field, "not a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(field, "not finite");
    return v;
  }
  // A JSON integer within [lo, hi] (also the range of int): "expected a whole number >= 0,
  // found 4294967297" rather than a silently truncated value.
  int integer(const nlohmann::json& j, const std::string& field, int lo = INT_MIN,
              int hi = INT_MAX) const {
    if (!j.is_number()) fail(field, "not a number");
    if (j.is_number_unsigned()) {
      // nlohmann reads every non-negative integer as unsigned: the lower bound counts too.
      const auto v = j.get<std::uint64_t>();
      if (v > static_cast<std::uint64_t>(hi) || (lo > 0 && v < static_cast<std::uint64_t>(lo)))
        fail(field, "expected " + wholeRange(lo, hi) + ", found " + std::to_string(v));
      return static_cast<int>(v);
    }
    if (j.is_number_integer()) {
      const auto v = j.get<std::int64_t>();
      if (v < lo || v > hi)
        fail(field, "expected " + wholeRange(lo, hi) + ", found " + std::to_string(v));
      return static_cast<int>(v);
    }
    fail(field, "expected " + wholeRange(lo, hi) + ", found " + j.dump());
  }
  // A number (integer-valued floats such as 3.0 included) that is a whole number in [lo, hi],
  // for formats whose writers print every number as a float (face-api, MediaPipe sizes).
  int wholeNumber(const nlohmann::json& j, const std::string& field, int lo = INT_MIN,
                  int hi = INT_MAX) const {
    if (j.is_number_integer()) return integer(j, field, lo, hi);
    const auto v = wholeInt(number(j, field), lo, hi);
    if (!v) fail(field, "expected " + wholeRange(lo, hi) + ", found " + j.dump());
    return *v;
  }
  bool boolean(const nlohmann::json& j, const std::string& field) const {
    if (!j.is_boolean()) fail(field, "not true or false");
    return j.get<bool>();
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
  // Checks j["format"] == format and returns its version(): FormatError "not a <what> file"
  // for another format.
  int formatVersion(const nlohmann::json& j, const char* format, int maxVersion,
                    const std::string& what) const {
    if (!j.is_object() || !j.contains("format") || j["format"] != format)
      fail("format", "not a " + what + " file (expected format \"" + format + "\")");
    return version(at(j, "version", ""), maxVersion, what);
  }
  std::vector<double> numbers(const nlohmann::json& j, const std::string& field) const {
    if (!j.is_array()) fail(field, "not a list");
    std::vector<double> out;
    out.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(number(j[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }
  // A list of numbers as a vector; with size >= 0 exactly that many ("expected 136 numbers,
  // found 135").
  Eigen::VectorXd vector(const nlohmann::json& j, const std::string& field,
                         Eigen::Index size = -1) const {
    const auto v = numbers(j, field);
    if (size >= 0 && static_cast<Eigen::Index>(v.size()) != size)
      fail(field,
           "expected " + std::to_string(size) + " numbers, found " + std::to_string(v.size()));
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
  // A list of rows of `cols` numbers each as a matrix.
  Eigen::MatrixXd matrix(const nlohmann::json& j, const std::string& field,
                         Eigen::Index cols) const {
    if (!j.is_array()) fail(field, "not a list");
    Eigen::MatrixXd m(static_cast<Eigen::Index>(j.size()), cols);
    for (std::size_t i = 0; i < j.size(); ++i)
      m.row(static_cast<Eigen::Index>(i)) =
          vector(j[i], field + "[" + std::to_string(i) + "]", cols).transpose();
    return m;
  }
  // D numbers as a vector ("expected D numbers").
  template <int D>
  Eigen::Matrix<double, D, 1> vector(const nlohmann::json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != D) fail(field, "expected " + std::to_string(D) + " numbers");
    Eigen::Matrix<double, D, 1> v;
    for (int k = 0; k < D; ++k) v[k] = number(j[k], field);
    return v;
  }
  // A list of D-number points; with count > 0 exactly that many ("expected 95 vertices, found
  // 94", `noun` naming what they are).
  template <int D, typename Points>
  Points pointList(const nlohmann::json& j, const std::string& field, std::size_t count = 0,
                   const char* noun = "points") const {
    if (!j.is_array()) fail(field, "not a list");
    if (count > 0 && j.size() != count)
      fail(field, "expected " + std::to_string(count) + " " + noun + ", found " +
                      std::to_string(j.size()));
    Points out;
    out.reserve(j.size());
    for (std::size_t i = 0; i < j.size(); ++i)
      out.push_back(vector<D>(j[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }
};

// Parses text as JSON; FormatError naming the file (with `what` before the parser's
// message) when it is not.
inline nlohmann::json parseJson(const std::string& text, const std::string& file,
                                const std::string& what = "not valid JSON") {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number beyond double (1e400): name the file.
    throw FormatError(what + ": " + e.what(), file);
  }
}

// Text of a document to write. Strings taken from files (scan names, labels, messages
// quoting them) may hold bytes that are not UTF-8; they are replaced by U+FFFD instead of
// failing the whole write (valid UTF-8 gives the same bytes as dump()).
inline std::string dumpJson(const nlohmann::json& j, int indent = -1) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

// Runs a parser's body; a json::exception it lets through (a type_error from value(), an
// out_of_range) becomes a FormatError naming the file, never "internal error: [json...]".
template <typename Body>
auto guardJson(const std::string& file, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(std::string("malformed: ") + e.what(), file);
  }
}

// A vector as a JSON list of numbers, a matrix as a list of its rows (full precision).
inline nlohmann::json vectorJson(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}
inline nlohmann::json matrixJson(const Eigen::MatrixXd& m) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) a.push_back(vectorJson(m.row(i).transpose()));
  return a;
}

// Points as JSON lists of numbers, as written (full precision).
inline nlohmann::json pointsJson(const Points2& ps) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : ps) a.push_back({p.x(), p.y()});
  return a;
}
inline nlohmann::json pointsJson(const Points3& ps) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : ps) a.push_back({p.x(), p.y(), p.z()});
  return a;
}

}  // namespace persona::detail
