#pragma once
// Shared by the fuzz targets: a reader may reject input only with spikenerf::Error. Any other
// exception is a bug; it is printed and turned into an abort so libFuzzer records the input.
#include "workloads/io/error.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>

namespace spikenerf::fuzz {

template <typename F>
void only_spikenerf_errors(const char* target, F&& f) {
  try {
    f();
  } catch (const spikenerf::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: non-spikenerf exception escaped the reader: %s\n", target, e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "%s: unknown exception escaped the reader\n", target);
    std::abort();
  }
}

// A property the target checks on accepted input failed.
#define SPIKENERF_FUZZ_CHECK(cond)                                                         \
  do {                                                                                     \
    if (!(cond)) {                                                                         \
      std::fprintf(stderr, "%s:%d: fuzz property failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                        \
    }                                                                                      \
  } while (0)

}  // namespace spikenerf::fuzz
