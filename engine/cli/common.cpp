#include "common.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>

namespace persona::cli {

namespace {
std::shared_ptr<std::atomic<bool>> g_cancel;
volatile std::sig_atomic_t g_interrupts = 0;

extern "C" void onSigint(int) {
  g_interrupts = g_interrupts + 1;
  if (g_cancel) g_cancel->store(true);
  if (g_interrupts >= 2) {
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
  }
}
}  // namespace

CLI::App* benchGroup(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App* a) { return a->get_name() == "bench"; }))
    return sub;
  CLI::App* bench = app.add_subcommand(
      "bench",
      "Benchmarks that print throughput figures (speed goals are checked here, not in tests)");
  bench->require_subcommand(1);
  return bench;
}

std::string workspaceAuthor() {
  const char* user = std::getenv("USER");
  return user ? user : "persona";
}

void addCommonOptions(CLI::App* sub, CommonOptions& o) {
  sub->add_flag("--json", o.json, "Print a machine-readable summary on stdout");
  sub->add_flag("-q,--quiet", o.quiet, "No progress bar");
  sub->add_option("-j,--threads", o.threads, "Worker threads (0: one per core)")
      ->capture_default_str();
}

struct Session::Impl {
  CommonOptions options;
  bool bar = false;
  std::mutex mutex;
  std::chrono::steady_clock::time_point lastDraw{};
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  bool drawn = false;
};

Session::Session(const CommonOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->bar = !options.quiet && ::isatty(STDERR_FILENO);
  g_cancel = std::make_shared<std::atomic<bool>>(false);
  g_interrupts = 0;
  std::signal(SIGINT, onSigint);
  std::signal(SIGTERM, onSigint);
}

Session::~Session() {
  finishProgress();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

bool Session::cancelled() const { return g_cancel && g_cancel->load(); }

Progress Session::progress(const std::string& label) {
  Impl* impl = impl_.get();
  return Progress(
      [impl, label](double f, const std::string& message) {
        if (!impl->bar) return;
        std::lock_guard lock(impl->mutex);
        const auto now = std::chrono::steady_clock::now();
        if (f < 1.0 && now - impl->lastDraw < std::chrono::milliseconds(100)) return;
        impl->lastDraw = now;
        const int width = 30;
        const int filled = static_cast<int>(f * width + 0.5);
        const double elapsed = std::chrono::duration<double>(now - impl->start).count();
        std::string bar(filled, '#');
        bar.resize(width, '.');
        std::fprintf(stderr, "\r\033[K%s [%s] %3d%%  %.0fs  %s", label.c_str(), bar.c_str(),
                     static_cast<int>(f * 100), elapsed, message.substr(0, 40).c_str());
        std::fflush(stderr);
        impl->drawn = true;
      },
      g_cancel);
}

void Session::finishProgress() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->drawn) {
    std::fprintf(stderr, "\n");
    impl_->drawn = false;
  }
}

void Session::emitJson(const nlohmann::json& summary) const {
  // Names from files (scan names, labels, error messages quoting them) may hold bytes that
  // are not UTF-8: replaced by U+FFFD so that the output stays valid JSON.
  if (impl_->options.json)
    std::cout << summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << std::endl;
}

void Session::say(const std::string& line) const {
  (impl_->options.json ? std::cerr : std::cout) << line << std::endl;
}

void Session::warn(const std::string& line) const {
  std::lock_guard lock(impl_->mutex);
  if (impl_->drawn) {
    std::fprintf(stderr, "\r\033[K");
  }
  std::cerr << line << std::endl;
}

}  // namespace persona::cli
