#include "persona/core/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <map>

#include "persona/core/error.h"
#include "persona/core/paths.h"

namespace persona {
namespace detail {
const std::map<std::string, std::string_view>& embeddedResources();
}

namespace {
std::string kindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a named pipe (FIFO)";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "not a regular file";
}

std::string readAll(const std::filesystem::path& path, std::uintmax_t maxBytes) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; the type is checked right after.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw IoError(std::string("cannot open for reading: ") + std::strerror(errno), path);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0)
    throw IoError(std::string("cannot stat: ") + std::strerror(errno), path);
  if (!S_ISREG(st.st_mode))
    throw IoError("is " + kindOf(st.st_mode) + ", not a regular file; cannot read it as data",
                  path);
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > maxBytes)
    throw FormatError("is " + std::to_string(size) + " bytes, more than the " +
                          std::to_string(maxBytes) + " its format allows",
                      path);
  std::string out(static_cast<std::size_t>(size), '\0');
  std::size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::read(fd, out.data() + done, out.size() - done);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      throw IoError(std::string("read failed: ") + std::strerror(errno), path);
    }
    if (n == 0) break;  // shrank while read: keep what is there
    done += static_cast<std::size_t>(n);
  }
  out.resize(done);
  return out;
}
}  // namespace

std::string readTextFile(const std::filesystem::path& path, std::uintmax_t maxBytes) {
  return readAll(path, maxBytes);
}

std::string readBinaryFile(const std::filesystem::path& path, std::uintmax_t maxBytes) {
  return readAll(path, maxBytes);
}

void requireRegularFile(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw IoError(std::string("cannot open for reading: ") + std::strerror(errno), path);
  if (!S_ISREG(st.st_mode))
    throw IoError("is " + kindOf(st.st_mode) + ", not a regular file; cannot read it as data",
                  path);
}

std::filesystem::path resolveInside(const std::filesystem::path& folder, const std::string& name,
                                    const std::string& file, const std::string& field) {
  if (name.empty()) throw FormatError("empty file name", file, -1, field);
  if (name.find('\0') != std::string::npos)
    throw FormatError("file name holds a NUL byte", file, -1, field);
  const std::filesystem::path rel = std::filesystem::path(name).lexically_normal();
  if (rel.is_absolute() || rel.has_root_name())
    throw FormatError(
        "file name '" + name + "' is absolute; it must name a file inside " + folder.string(), file,
        -1, field);
  if (!rel.empty() && *rel.begin() == "..")
    throw FormatError("file name '" + name + "' leads out of " + folder.string(), file, -1, field);
  return folder / rel;
}

void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw IoError("is a directory; give the name of a file to write", path);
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

bool isWithinDirectory(const std::filesystem::path& path, const std::filesystem::path& dir) {
  std::error_code ec;
  const auto p = std::filesystem::weakly_canonical(path, ec);
  if (ec) return false;
  const auto d = std::filesystem::weakly_canonical(dir, ec);
  if (ec || d.empty()) return false;
  return std::mismatch(d.begin(), d.end(), p.begin(), p.end()).first == d.end();
}

}  // namespace persona
