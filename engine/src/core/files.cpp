#include "persona/core/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "persona/core/error.h"

namespace persona {
namespace detail {
const std::map<std::string, std::string_view>& embeddedResources();
}

namespace {
std::string readAll(const std::filesystem::path& path, std::ios::openmode mode) {
  std::ifstream in(path, mode);
  if (!in) throw IoError(std::string("cannot open for reading: ") + std::strerror(errno), path);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError("read failed", path);
  return ss.str();
}
}  // namespace

std::string readTextFile(const std::filesystem::path& path) { return readAll(path, std::ios::in); }

std::string readBinaryFile(const std::filesystem::path& path) {
  return readAll(path, std::ios::in | std::ios::binary);
}

void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path tmp =
      path.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(std::string("cannot create: ") + std::strerror(errno), path);
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw IoError("write failed: " + why, path);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw IoError("write failed: " + why, path);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw IoError("cannot replace file: " + why, path);
  }
}

void ensureDirectory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError("cannot create directory: " + ec.message(), dir);
}

std::string_view resource(const std::string& name) {
  const auto& table = detail::embeddedResources();
  auto it = table.find(name);
  if (it == table.end()) throw InvalidArgument("no such built-in resource", name);
  return it->second;
}

}  // namespace persona
