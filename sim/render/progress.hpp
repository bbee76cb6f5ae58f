#pragma once
// A thread-safe progress bar on stderr: done/total units, a rate and the ETA. It redraws at
// most 4 times a second on a terminal and once every 5 s otherwise (logs stay short).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace spikenerf::render {

class Progress {
 public:
  Progress(std::string label, uint64_t total, std::string unit, bool enabled = true);
  ~Progress();
  // `items` extra things processed (e.g. samples) for the rate column.
  void add(uint64_t units, uint64_t items = 0);
  void finish();

 private:
  void draw(bool final);
  std::string label_, unit_;
  uint64_t total_;
  bool enabled_, tty_, finished_ = false;
  std::atomic<uint64_t> done_{0}, items_{0};
  std::chrono::steady_clock::time_point start_, last_;
  std::mutex mu_;
};

}  // namespace spikenerf::render
