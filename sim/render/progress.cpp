#include "sim/render/progress.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <cstdio>

namespace spikenerf::render {

namespace {
std::string human(double v) {
  if (v >= 1e9) return fmt::format("{:.2f}G", v / 1e9);
  if (v >= 1e6) return fmt::format("{:.2f}M", v / 1e6);
  if (v >= 1e3) return fmt::format("{:.1f}k", v / 1e3);
  return fmt::format("{:.0f}", v);
}
std::string clock_str(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--";
  const long t = static_cast<long>(s + 0.5);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, (t / 60) % 60, t % 60)
                   : fmt::format("{}:{:02}", t / 60, t % 60);
}
}  // namespace

Progress::Progress(std::string label, uint64_t total, std::string unit, bool enabled)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), enabled_(enabled),
      tty_(isatty(fileno(stderr)) != 0), start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::add(uint64_t units, uint64_t items) {
  done_ += units;
  items_ += items;
  if (!enabled_) return;
  std::lock_guard<std::mutex> lk(mu_);
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.25 : 5.0)) return;
  last_ = now;
  draw(false);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lk(mu_);
  if (finished_) return;
  finished_ = true;
  if (enabled_) draw(true);
}

void Progress::draw(bool final) {
  const uint64_t d = done_.load(), it = items_.load();
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = total_ ? static_cast<double>(d) / static_cast<double>(total_) : 1.0;
  const int width = 24, fill = static_cast<int>(frac * width + 1e-9);
  std::string bar(static_cast<size_t>(fill), '#');
  bar.resize(width, '.');
  const double eta = d ? el * (static_cast<double>(total_) - d) / d : -1;
  std::string line = fmt::format("{} [{}] {}/{} {}  {} samples/s  {} {}", label_, bar, d, total_, unit_,
                                 human(el > 0 ? it / el : 0), final ? "took" : "ETA",
                                 clock_str(final ? el : eta));
  if (tty_)
    fmt::print(stderr, "\r{}\x1b[K{}", line, final ? "\n" : "");
  else
    fmt::print(stderr, "{}\n", line);
  std::fflush(stderr);
}

}  // namespace spikenerf::render
