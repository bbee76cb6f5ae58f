// Dataset JSON loader: arbitrary bytes as transforms_train.json in a scratch folder that also
// holds one valid 4x4 RGBA image at train/r_0.png, then load_dataset. Inputs with ".." (or an
// escaped dot) are skipped: following a file_path out of the folder is not what is fuzzed here,
// and it could make the loader read /dev or /proc.
#include "tests/fuzz/fuzz_common.hpp"
#include "workloads/dataset/dataset.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/image.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>

namespace {

const std::string& scratch() {
  static const std::string dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("spikenerf_fuzz_dataset_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d / "train");
    spikenerf::Image im(4, 4, 4, 0.5f);
    spikenerf::write_png((d / "train" / "r_0.png").string(), im);
    return d.string();
  }();
  return dir;
}

bool skipped(const std::string& s) {
  if (s.find("..") != std::string::npos) return true;
  for (size_t i = 0; i + 1 < s.size(); ++i)
    if (s[i] == '\\' && (s[i + 1] == 'u' || s[i + 1] == 'U')) return true;
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (skipped(text)) return 0;
  const std::string& dir = scratch();
  spikenerf::write_file_atomic(dir + "/transforms_train.json", text);
  spikenerf::fuzz::only_spikenerf_errors("dataset", [&] {
    const auto ds = spikenerf::dataset::load_dataset(dir, "train");
    SPIKENERF_FUZZ_CHECK(ds.size() >= 1 && ds.images.size() == ds.size());
    for (const auto& c : ds.cams) {
      SPIKENERF_FUZZ_CHECK(std::isfinite(c.focal) && c.focal > 0);
      SPIKENERF_FUZZ_CHECK(c.c2w.allFinite());
    }
  });
  return 0;
}
