#pragma once
// Oracles shared by the fuzz targets: what a reader accepted, the matching writer must write
// back in a form the reader accepts again (else `persona` would write files it cannot read).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

namespace persona::fuzz {

// Calls reread(written); any exception from it is a crash (the writer's output was rejected).
template <typename Reread>
void mustReread(const std::string& written, const char* format, Reread&& reread) {
  try {
    reread(written);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "persona-fuzz: %s written from an accepted input is rejected: %s\n",
                 format, e.what());
    std::abort();
  }
}

}  // namespace persona::fuzz
