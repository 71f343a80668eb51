#pragma once
// Shared by the libFuzzer targets of tests/fuzz (README.md, "Fuzzing").
//
// A parser may reject its input only with the persona::Error family (core/error.h): that is
// what the CLI and the studio turn into a one-line message naming the file. Any other
// std::exception escaping a parser is an "internal error" for the user; it is reported here
// and, with PERSONA_FUZZ_STRICT=1 in the environment, counts as a crash. Anything else (a
// signal, a sanitizer report, an exception of another type, a leak) is a crash.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "persona/core/error.h"

namespace persona::fuzz {

inline bool strict() {
  static const bool on = [] {
    const char* v = std::getenv("PERSONA_FUZZ_STRICT");
    return v && *v && std::string(v) != "0";
  }();
  return on;
}

inline std::string bytes(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

template <typename Fn>
int run(Fn&& fn) {
  try {
    fn();
  } catch (const persona::Error&) {
    // The documented way to reject bad data.
  } catch (const std::exception& e) {
    if (strict()) {
      std::fprintf(stderr, "persona-fuzz: exception outside persona::Error: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}

}  // namespace persona::fuzz
