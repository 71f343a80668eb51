#include "persona/track/plugin.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "core/json_fields.h"
#include "persona/core/files.h"
#include "persona/core/module.h"
#include "persona/core/paths.h"
#include "persona/track/importers.h"

extern char** environ;

namespace persona {

using nlohmann::json;

namespace {
std::string pluginMessage(const std::string& plugin, int frame, const std::string& what) {
  std::string where = "plugin '" + plugin + "'";
  where += frame >= 0 ? " at frame " + std::to_string(frame) : " during start-up";
  return where + ": " + what;
}
}  // namespace

PluginError::PluginError(const std::string& plugin, int frame, const std::string& what)
    : Error(pluginMessage(plugin, frame, what)), plugin_(plugin), frame_(frame) {}

bool PluginManifest::supports(const std::string& op) const {
  return std::find(operations.begin(), operations.end(), op) != operations.end();
}

namespace {
PluginManifest readPluginManifestBody(const std::filesystem::path& path) {
  const std::string file = path.string();
  const json j = detail::parseJson(readTextFile(path, kMaxLandmarkFileBytes), file);
  auto fail = [&](const std::string& field, const std::string& what) -> void {
    throw FormatError(what, file, -1, field);
  };
  if (!j.is_object()) fail("", "a plugin manifest is a JSON object");
  PluginManifest m;
  m.file = path;
  m.dir = path.parent_path();
  if (!j.contains("name") || !j["name"].is_string() || j["name"].get<std::string>().empty())
    fail("name", "missing or not a string");
  m.name = j["name"].get<std::string>();
  m.kind = j.value("kind", "tracker");
  if (m.kind != "tracker") fail("kind", "unknown plugin kind '" + m.kind + "' (expected tracker)");
  m.description = j.value("description", "");
  if (!j.contains("protocol")) fail("protocol", "missing");
  m.protocol = detail::JsonFields{file}.integer(j["protocol"], "protocol");
  if (m.protocol > kPluginProtocolVersion)
    throw VersionError("needs tracker protocol " + std::to_string(m.protocol) +
                           ", this engine speaks up to " + std::to_string(kPluginProtocolVersion),
                       file, -1, "protocol");
  if (m.protocol < 1) fail("protocol", "must be at least 1");
  if (!j.contains("command") || !j["command"].is_array() || j["command"].empty())
    fail("command", "missing (a list: program and arguments)");
  for (const auto& a : j["command"]) {
    if (!a.is_string()) fail("command", "entries must be strings");
    m.command.push_back(a.get<std::string>());
  }
  if (!j.contains("operations") || !j["operations"].is_array())
    fail("operations", "missing (a list of detect, landmarks)");
  for (const auto& a : j["operations"]) {
    if (!a.is_string() || (a != "detect" && a != "landmarks"))
      fail("operations", "entries must be 'detect' or 'landmarks'");
    m.operations.push_back(a.get<std::string>());
  }
  if (!m.supports("detect")) fail("operations", "a tracker must support 'detect'");
  if (j.contains("outputs")) {
    const json& o = j["outputs"];
    if (!o.is_object()) fail("outputs", "not an object");
    if (o.contains("scheme") && !o["scheme"].is_string()) fail("outputs.scheme", "not a string");
    m.scheme = o.value("scheme", "ibug68");
    const bool mesh = m.scheme == kMediaPipeMeshScheme;
    if (m.scheme != "ibug68" && !mesh)
      fail("outputs.scheme", "unknown scheme '" + m.scheme + "' (ibug68 or mediapipe478)");
    if (o.contains("points") && !o["points"].is_number_integer())
      fail("outputs.points", "not a whole number");
    m.points = o.value("points", mesh ? 478 : ibug::kCount);
    if (!mesh && m.points != ibug::kCount) fail("outputs.points", "must be 68 for ibug68");
    if (mesh && m.points != 478 && m.points != 468)
      fail("outputs.points", "must be 478 or 468 for mediapipe478");
    m.descriptorSize = o.value("descriptor", 0);
    if (m.descriptorSize < 0) fail("outputs.descriptor", "must not be negative");
  }
  if (j.contains("startup_timeout")) {
    if (!j["startup_timeout"].is_number() || j["startup_timeout"].get<double>() <= 0)
      fail("startup_timeout", "must be a positive number of seconds");
    m.startupTimeout = j["startup_timeout"].get<double>();
  }
  if (j.contains("frame_timeout")) {
    if (!j["frame_timeout"].is_number() || j["frame_timeout"].get<double>() <= 0)
      fail("frame_timeout", "must be a positive number of seconds");
    m.frameTimeout = j["frame_timeout"].get<double>();
  }
  if (j.contains("crop_size")) {
    if (!j["crop_size"].is_number_integer() || j["crop_size"].get<int>() < 32)
      fail("crop_size", "must be a whole number of pixels, at least 32");
    m.cropSize = j["crop_size"].get<int>();
  }
  if (j.contains("identity_threshold")) {
    const json& t = j["identity_threshold"];
    if (!t.is_number() || !(t.get<double>() > 0) || !std::isfinite(t.get<double>()))
      fail("identity_threshold", "must be a positive number (a descriptor distance)");
    m.identityThreshold = t.get<double>();
  }
  if (j.contains("photo_settings")) {
    if (!j["photo_settings"].is_object()) fail("photo_settings", "not an object");
    for (const auto& [k, v] : j["photo_settings"].items()) {
      if (!v.is_string()) fail("photo_settings." + k, "not a string");
      m.photoSettings[k] = v.get<std::string>();
    }
  }
  return m;
}
}  // namespace

PluginManifest readPluginManifest(const std::filesystem::path& path) {
  return detail::guardJson(path.string(), [&] { return readPluginManifestBody(path); });
}

std::vector<std::filesystem::path> pluginSearchPath(
    const std::vector<std::filesystem::path>& extra) {
  std::vector<std::filesystem::path> out = extra;
  for (auto& dir : detail::pathsFromEnvironment("PERSONA_PLUGIN_PATH")) out.push_back(dir);
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return out;
  // Installed: <prefix>/bin/persona finds <prefix>/share/persona/plugins.
  out.push_back(exe.parent_path().parent_path() / "share" / "persona" / "plugins");
#if defined(PERSONA_SOURCE_PLUGINS_DIR) && defined(PERSONA_BUILD_TREE_DIR)
  // A program run from the build tree it was built in uses the source tree's plugins; an
  // installed copy never looks there.
  if (isWithinDirectory(exe, PERSONA_BUILD_TREE_DIR)) out.emplace_back(PERSONA_SOURCE_PLUGINS_DIR);
#endif
  return out;
}

std::vector<PluginManifest> discoverPlugins(const std::vector<std::filesystem::path>& searchPath,
                                            std::vector<std::string>* problems) {
  std::vector<PluginManifest> out;
  for (const auto& dir : searchPath) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) continue;
    std::vector<std::filesystem::path> manifests;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.is_directory() && std::filesystem::exists(e.path() / "plugin.json"))
        manifests.push_back(e.path() / "plugin.json");
    std::sort(manifests.begin(), manifests.end());
    for (const auto& m : manifests) {
      try {
        PluginManifest p = readPluginManifest(m);
        if (std::none_of(out.begin(), out.end(), [&](const auto& q) { return q.name == p.name; }))
          out.push_back(std::move(p));
      } catch (const Error& e) {
        if (problems) problems->push_back(e.what());
      }
    }
  }
  return out;
}

PluginManifest findPlugin(const std::string& name, const std::vector<std::filesystem::path>& path) {
  std::vector<std::string> problems;
  const auto all = discoverPlugins(path, &problems);
  for (const auto& p : all)
    if (p.name == name) return p;
  std::string found;
  for (const auto& p : all) found += (found.empty() ? "" : ", ") + p.name;
  std::string searched;
  for (const auto& d : path) searched += (searched.empty() ? "" : ", ") + d.string();
  std::string msg = "no tracker plugin named '" + name +
                    "' (found: " + (found.empty() ? "none" : found) + "; searched " + searched +
                    ")";
  for (const auto& pr : problems) msg += "; " + pr;
  throw InvalidArgument(msg);
}

// ---------------------------------------------------------------------------- process
struct TrackerProcess::Impl {
  PluginManifest manifest;
  PluginProcessOptions options;
  pid_t pid = -1;
  int toChild = -1;    // child's stdin
  int fromChild = -1;  // child's stdout
  int errFd = -1;      // unlinked temporary file holding the child's stderr
  std::string buffer;  // bytes read from stdout, not yet consumed
  std::string ready;
  bool dead = false;
  std::string deathReason;

  using Clock = std::chrono::steady_clock;

  ~Impl() { shutdown(); }

  // Stops the plugin and throws; its last line of error output is quoted unless the
  // message is the plugin's own report.
  [[noreturn]] void fail(int frame, const std::string& what, bool quoteStderr = true) {
    const std::string tail = quoteStderr ? stderrTail() : std::string();
    kill();
    deathReason = what;
    throw PluginError(manifest.name, frame, what + tail);
  }

  std::string stderrTail() const {
    if (errFd < 0) return {};
    const off_t size = ::lseek(errFd, 0, SEEK_END);
    if (size <= 0) return {};
    const off_t from = std::max<off_t>(0, size - 600);
    std::string s(static_cast<std::size_t>(size - from), '\0');
    const ssize_t n = ::pread(errFd, s.data(), s.size(), from);
    if (n <= 0) return {};
    s.resize(static_cast<std::size_t>(n));
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    const auto nl = s.rfind('\n');
    std::string last = nl == std::string::npos ? s : s.substr(nl + 1);
    if (last.size() > 300) last = last.substr(0, 300) + "...";
    return last.empty() ? std::string() : " (its last error output: " + last + ")";
  }

  // Waits up to `seconds` for the child to exit; a description of how it ended, or empty.
  std::string reap(double seconds) {
    if (pid <= 0) return {};
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      int status = 0;
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        pid = -1;
        if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
        if (WIFSIGNALED(status)) {
          const int sig = WTERMSIG(status);
          return "killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
        }
        return "ended";
      }
      if (r < 0) {
        pid = -1;
        return "ended";
      }
      if (Clock::now() >= until) return {};
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  void closeFds() {
    for (int* fd : {&toChild, &fromChild, &errFd})
      if (*fd >= 0) {
        ::close(*fd);
        *fd = -1;
      }
  }

  void kill() {
    dead = true;
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      reap(5.0);
    }
    if (toChild >= 0) {
      ::close(toChild);
      toChild = -1;
    }
    if (fromChild >= 0) {
      ::close(fromChild);
      fromChild = -1;
    }
  }

  void shutdown() {
    if (pid > 0 && !dead) {
      // Closing stdin asks the plugin to finish; it gets a moment, then is killed.
      if (toChild >= 0) {
        ::close(toChild);
        toChild = -1;
      }
      if (reap(2.0).empty() && pid > 0) {
        ::kill(pid, SIGKILL);
        reap(5.0);
      }
    }
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      reap(5.0);
    }
    closeFds();
  }

  [[noreturn]] void crashed(int frame, const char* doing) {
    const std::string how = reap(2.0);
    fail(frame, std::string("crashed while ") + doing + (how.empty() ? "" : " (" + how + ")"));
  }

  void spawn() {
    int in[2], out[2];
    if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0)
      throw PluginError(manifest.name, -1,
                        std::string("cannot create pipes: ") + std::strerror(errno));
    char tmpl[] = "/tmp/persona-plugin-stderr-XXXXXX";
    errFd = ::mkostemp(tmpl, O_CLOEXEC);
    if (errFd >= 0) ::unlink(tmpl);
    ::fcntl(in[1], F_SETPIPE_SZ, 1 << 20);
    ::fcntl(out[0], F_SETPIPE_SZ, 1 << 20);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, in[0], 0);
    posix_spawn_file_actions_adddup2(&fa, out[1], 1);
    if (errFd >= 0) posix_spawn_file_actions_adddup2(&fa, errFd, 2);
    posix_spawn_file_actions_addchdir_np(&fa, manifest.dir.c_str());
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t def;
    sigemptyset(&def);
    sigaddset(&def, SIGPIPE);
    sigaddset(&def, SIGINT);
    posix_spawnattr_setsigdefault(&attr, &def);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);  // Ctrl-C goes to the engine, which stops the plugin
    std::vector<std::string> args = manifest.command;
    // A program given with a relative path is in the plugin's folder.
    if (args[0].find('/') != std::string::npos && std::filesystem::path(args[0]).is_relative())
      args[0] = (manifest.dir / args[0]).string();
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = ::posix_spawnp(&pid, argv[0], &fa, &attr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    ::close(in[0]);
    ::close(out[1]);
    toChild = in[1];
    fromChild = out[0];
    if (rc != 0) {
      pid = -1;
      dead = true;
      closeFds();
      throw PluginError(manifest.name, -1,
                        "cannot start '" + manifest.command[0] + "': " + std::strerror(rc));
    }
    ::fcntl(toChild, F_SETFL, ::fcntl(toChild, F_GETFL) | O_NONBLOCK);
    // A plugin that dies must give an error, not a SIGPIPE that kills the engine.
    static const bool ignored = [] {
      ::signal(SIGPIPE, SIG_IGN);
      return true;
    }();
    (void)ignored;
  }

  void writeAll(int frame, const char* data, std::size_t size, Clock::time_point deadline) {
    while (size > 0) {
      const ssize_t n = ::write(toChild, data, size);
      if (n > 0) {
        data += n;
        size -= static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
        if (left.count() <= 0) timeout(frame);
        checkCancel();
        pollfd p{toChild, POLLOUT, 0};
        ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 100)));
        if (p.revents & (POLLERR | POLLHUP)) crashed(frame, "reading its input");
        continue;
      }
      crashed(frame, "reading its input");
    }
  }

  void checkCancel() {
    if (options.cancel && options.cancel->load()) {
      kill();
      deathReason = "cancelled";
      throw Cancelled();
    }
  }

  [[noreturn]] void timeout(int frame) {
    const double s = frame < 0 ? startupTimeout() : frameTimeout();
    fail(frame, "no answer within " + text(s) + " s (timeout; the plugin was stopped)");
  }

  static std::string text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
  }

  std::string readLine(int frame, Clock::time_point deadline) {
    for (;;) {
      const auto nl = buffer.find('\n');
      if (nl != std::string::npos) {
        std::string line = buffer.substr(0, nl);
        buffer.erase(0, nl + 1);
        return line;
      }
      if (buffer.size() > (64u << 20)) fail(frame, "malformed output: a line longer than 64 MiB");
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0) timeout(frame);
      checkCancel();
      pollfd p{fromChild, POLLIN, 0};
      const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 100)));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) continue;
      char chunk[65536];
      const ssize_t n = ::read(fromChild, chunk, sizeof chunk);
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) crashed(frame, frame < 0 ? "starting" : "working on the frame");
      buffer.append(chunk, static_cast<std::size_t>(n));
    }
  }

  json readMessage(int frame, Clock::time_point deadline) {
    const std::string line = readLine(frame, deadline);
    json j;
    try {
      j = json::parse(line);
    } catch (const json::exception&) {  // parse_error, or out_of_range for 1e400
      fail(frame, "malformed output (not a JSON line): '" + line.substr(0, 120) + "'");
    }
    if (!j.is_object())
      fail(frame, "malformed output (not a JSON object): '" + line.substr(0, 120) + "'");
    if (j.contains("error")) {
      const std::string e =
          j["error"].is_string() ? j["error"].get<std::string>() : j["error"].dump();
      fail(frame, "reported an error: " + e, false);
    }
    return j;
  }

  double startupTimeout() const {
    return options.startupTimeout > 0 ? options.startupTimeout : manifest.startupTimeout;
  }
  double frameTimeout() const {
    return options.frameTimeout > 0 ? options.frameTimeout : manifest.frameTimeout;
  }
  Clock::time_point deadlineIn(double s) const {
    return Clock::now() +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }

  void checkAlive(int frame) {
    if (dead) throw PluginError(manifest.name, frame, "is no longer running (" + deathReason + ")");
  }

  json request(int frame, const json& header, const std::string& payload) {
    checkAlive(frame);
    const auto deadline = deadlineIn(frameTimeout());
    const std::string line = header.dump() + "\n";
    writeAll(frame, line.data(), line.size(), deadline);
    if (!payload.empty()) writeAll(frame, payload.data(), payload.size(), deadline);
    json reply = readMessage(frame, deadline);
    if (!reply.contains("frame") || reply["frame"] != frame)
      fail(frame, "malformed output: answer is not for frame " + std::to_string(frame) + ": '" +
                      reply.dump().substr(0, 120) + "'");
    if (!reply.contains("faces") || !reply["faces"].is_array())
      fail(frame, "malformed output: no 'faces' list in '" + reply.dump().substr(0, 120) + "'");
    return reply;
  }

  // A face's points (and mesh and pose, when the plugin sends them), in the pixels of the
  // image it saw. With `mayBeEmpty` (landmark answers) a face without points is a crop in
  // which the plugin found no face.
  FaceLandmarks face(int frame, const json& face, const char* what, bool mayBeEmpty = false) {
    if (!face.is_object())
      fail(frame, std::string("malformed output: ") + what + " is not an object");
    FaceLandmarks out;
    if (mayBeEmpty && (!face.contains("points") || face["points"].empty())) return out;
    Points2 pts = points(frame, face, what);
    if (manifest.scheme == kMediaPipeMeshScheme) {
      out.points = ibugFromMediaPipe(pts);
      out.mesh = std::move(pts);
    } else {
      out.points = std::move(pts);
    }
    if (face.contains("pose")) out.pose = pose(frame, face["pose"], what);
    return out;
  }

  HeadPose pose(int frame, const json& j, const char* what) {
    const std::string bad = std::string("malformed output: ") + what + "'s pose ";
    auto three = [&](const char* key) {
      const json& v = j[key];
      if (!v.is_array() || v.size() != 3) fail(frame, bad + key + " is not 3 numbers");
      Eigen::Vector3d r;
      for (int k = 0; k < 3; ++k) {
        if (!v[k].is_number() || !std::isfinite(v[k].get<double>()))
          fail(frame, bad + key + " is not 3 numbers");
        r[k] = v[k].get<double>();
      }
      return r;
    };
    if (!j.is_object() || !j.contains("rotation")) fail(frame, bad + "has no rotation");
    HeadPose p;
    p.rotation = three("rotation");
    if (j.contains("translation")) p.translation = three("translation");
    p.source = manifest.name;
    return p;
  }

  Points2 points(int frame, const json& face, const char* what) {
    if (!face.is_object() || !face.contains("points") || !face["points"].is_array())
      fail(frame, std::string("malformed output: ") + what + " has no 'points' list");
    const json& p = face["points"];
    const std::size_t n = static_cast<std::size_t>(manifest.points);
    if (p.size() != 2 * n)
      fail(frame, std::string("malformed output: ") + what + " has " + std::to_string(p.size()) +
                      " coordinates, expected " + std::to_string(2 * n) + " (" + std::to_string(n) +
                      " points)");
    Points2 out;
    for (std::size_t i = 0; i < p.size(); i += 2) {
      if (!p[i].is_number() || !p[i + 1].is_number())
        fail(frame, std::string("malformed output: ") + what + " point " + std::to_string(i / 2) +
                        " is not a number");
      const double x = p[i].get<double>(), y = p[i + 1].get<double>();
      if (!std::isfinite(x) || !std::isfinite(y))
        fail(frame, std::string("malformed output: ") + what + " point is not finite");
      out.emplace_back(x, y);
    }
    return out;
  }
};

TrackerProcess::TrackerProcess(const PluginManifest& manifest, const PluginProcessOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->manifest = manifest;
  impl_->options = options;
  impl_->spawn();
  json settings = json::object();
  for (const auto& [k, v] : options.settings) settings[k] = v;
  const json init = {{"op", "init"}, {"protocol", kPluginProtocolVersion}, {"settings", settings}};
  const auto deadline = impl_->deadlineIn(impl_->startupTimeout());
  const std::string line = init.dump() + "\n";
  impl_->writeAll(-1, line.data(), line.size(), deadline);
  const json ready = impl_->readMessage(-1, deadline);
  if (!ready.value("ready", false))
    impl_->fail(-1, "malformed output: expected a ready message, got '" +
                        ready.dump().substr(0, 120) + "'");
  if (ready.contains("protocol") && ready["protocol"].is_number_integer() &&
      ready["protocol"].get<std::int64_t>() > kPluginProtocolVersion)
    impl_->fail(-1, "speaks protocol " + ready["protocol"].dump() + ", this engine up to " +
                        std::to_string(kPluginProtocolVersion));
  impl_->ready = ready.dump();
}

TrackerProcess::~TrackerProcess() = default;

std::string TrackerProcess::name() const { return impl_->manifest.name; }
bool TrackerProcess::hasDescriptors() const { return impl_->manifest.descriptorSize > 0; }
std::string TrackerProcess::meshScheme() const {
  return impl_->manifest.scheme == kMediaPipeMeshScheme ? impl_->manifest.scheme : std::string();
}
double TrackerProcess::identityThreshold() const { return impl_->manifest.identityThreshold; }
const PluginManifest& TrackerProcess::manifest() const { return impl_->manifest; }
std::string TrackerProcess::readyInfo() const { return impl_->ready; }

std::vector<DetectedFace> TrackerProcess::detect(int frame, const RgbImage& image,
                                                 bool descriptors) {
  const json header = {{"op", "detect"},
                       {"frame", frame},
                       {"width", image.width},
                       {"height", image.height},
                       {"descriptors", descriptors && hasDescriptors()},
                       {"bytes", image.rgb.size()}};
  const json reply = impl_->request(
      frame, header,
      std::string(reinterpret_cast<const char*>(image.rgb.data()), image.rgb.size()));
  std::vector<DetectedFace> out;
  for (const json& f : reply["faces"]) {
    DetectedFace d;
    static_cast<FaceLandmarks&>(d) = impl_->face(frame, f, "a detected face");
    if (!f.contains("box") || !f["box"].is_array() || f["box"].size() != 4)
      impl_->fail(frame, "malformed output: a detected face has no 'box' [x, y, width, height]");
    double b[4];
    for (int k = 0; k < 4; ++k) {
      if (!f["box"][k].is_number())
        impl_->fail(frame, "malformed output: box entry is not a number");
      b[k] = f["box"][k].get<double>();
    }
    d.box = {b[0], b[1], b[2], b[3]};
    d.score = f.value("score", 1.0);
    if (f.contains("descriptor")) {
      if (!f["descriptor"].is_array())
        impl_->fail(frame, "malformed output: 'descriptor' is not a list");
      for (const auto& v : f["descriptor"]) {
        if (!v.is_number())
          impl_->fail(frame, "malformed output: descriptor entry is not a number");
        d.descriptor.push_back(v.get<float>());
      }
      if (static_cast<int>(d.descriptor.size()) != impl_->manifest.descriptorSize)
        impl_->fail(frame, "malformed output: descriptor has " +
                               std::to_string(d.descriptor.size()) + " values, the manifest says " +
                               std::to_string(impl_->manifest.descriptorSize));
    }
    out.push_back(std::move(d));
  }
  return out;
}

std::vector<FaceLandmarks> TrackerProcess::landmarks(int frame, const RgbImage& image,
                                                     const std::vector<Box>& boxes) {
  if (!impl_->manifest.supports("landmarks")) {
    // A detect-only plugin: detect and keep, per box, the face that overlaps it most.
    const auto faces = detect(frame, image, false);
    std::vector<FaceLandmarks> out;
    for (const Box& b : boxes) {
      double best = 0;
      FaceLandmarks pick;
      for (const auto& f : faces)
        if (double v = b.iou(f.box); v > best) {
          best = v;
          pick = f;
        }
      out.push_back(pick);
    }
    return out;
  }
  // The engine crops: only the face regions travel over the pipe, at most cropSize wide.
  const cv::Mat full(image.height, image.width, CV_8UC3,
                     const_cast<std::uint8_t*>(image.rgb.data()));
  json crops = json::array();
  std::string payload;
  struct Map {
    double x0, y0, scale;
  };
  std::vector<Map> maps;
  for (const Box& b : boxes) {
    const int x0 = std::clamp(static_cast<int>(std::floor(b.x)), 0, image.width - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor(b.y)), 0, image.height - 1);
    const int x1 = std::clamp(static_cast<int>(std::ceil(b.x + b.width)), x0 + 1, image.width);
    const int y1 = std::clamp(static_cast<int>(std::ceil(b.y + b.height)), y0 + 1, image.height);
    cv::Mat crop = full(cv::Rect(x0, y0, x1 - x0, y1 - y0));
    const int longer = std::max(crop.cols, crop.rows);
    double scale = 1.0;
    cv::Mat sent = crop;
    const int cropSize =
        impl_->options.cropSize > 0 ? impl_->options.cropSize : impl_->manifest.cropSize;
    if (longer > cropSize) {
      scale = static_cast<double>(cropSize) / longer;
      cv::resize(crop, sent,
                 cv::Size(std::max(1, static_cast<int>(std::lround(crop.cols * scale))),
                          std::max(1, static_cast<int>(std::lround(crop.rows * scale)))),
                 0, 0, cv::INTER_AREA);
      scale = static_cast<double>(sent.cols) / crop.cols;
    }
    if (!sent.isContinuous()) sent = sent.clone();
    crops.push_back({{"width", sent.cols}, {"height", sent.rows}});
    payload.append(reinterpret_cast<const char*>(sent.data), sent.total() * 3);
    maps.push_back({static_cast<double>(x0), static_cast<double>(y0), scale});
  }
  const json header = {
      {"op", "landmarks"}, {"frame", frame}, {"crops", crops}, {"bytes", payload.size()}};
  const json reply = impl_->request(frame, header, payload);
  if (reply["faces"].size() != boxes.size())
    impl_->fail(frame, "malformed output: " + std::to_string(reply["faces"].size()) +
                           " answers for " + std::to_string(boxes.size()) + " crops");
  std::vector<FaceLandmarks> out;
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    FaceLandmarks f = impl_->face(frame, reply["faces"][k], "a landmark answer", true);
    for (Points2* p : {&f.points, &f.mesh})
      for (auto& q : *p)
        q = Point2(maps[k].x0 + q.x() / maps[k].scale, maps[k].y0 + q.y() / maps[k].scale);
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace persona
