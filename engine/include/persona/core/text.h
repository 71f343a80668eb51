#pragma once
// Small text-parsing helpers shared by the readers of text formats.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace persona::text {

std::string_view trim(std::string_view s);
// Splits on runs of blanks (space, tab, CR).
std::vector<std::string_view> splitBlanks(std::string_view s);
// Splits on a separator, keeping empty fields; fields are trimmed.
std::vector<std::string_view> split(std::string_view s, char separator);
// Whole-field numeric parses (locale-independent); "nan"/"inf" parse and are returned as such.
std::optional<double> toDouble(std::string_view s);
std::optional<long> toLong(std::string_view s);
// True when s is well-formed UTF-8 (no stray continuation byte, overlong form, surrogate
// or code point above U+10FFFF): names read from disk must be, to appear in JSON files.
bool isValidUtf8(std::string_view s);
// The numbers with 'separator' between them; past 'maxItems' of them, separator and "...".
std::string joinIntegers(const std::vector<int>& v, std::string_view separator,
                         std::size_t maxItems = SIZE_MAX);
// A camelCase member name in separated lower-case words: "lipClosure" → "lip_closure" with
// '_', "handNoise2D" → "hand-noise-2d" with '-' (a digit after a letter starts a word).
std::string separateWords(std::string_view camel, char separator);
// Shortest representation that reads back to the same double.
std::string formatDouble(double v);
// 64-bit FNV-1a hash of the bytes (stable across platforms; not cryptographic).
std::uint64_t fnv1a64(std::string_view bytes);
// A file content's identity: "fnv1a64:" and the 16 hex digits of fnv1a64(bytes).
std::string contentIdentity(std::string_view bytes);

}  // namespace persona::text
