// safetensors reader: arbitrary bytes -> parse. An accepted file must survive a round trip
// through the writer unchanged (same metadata, dtypes, shapes and bytes).
#include "tests/fuzz/fuzz_common.hpp"
#include "workloads/io/safetensors.hpp"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace st = spikenerf::safetensors;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  spikenerf::fuzz::only_spikenerf_errors("safetensors", [&] {
    const st::File f = st::parse(bytes, "fuzz.safetensors");
    uint64_t total = 0;
    for (const auto& [name, t] : f.tensors) {
      SPIKENERF_FUZZ_CHECK(t.data.size() == static_cast<uint64_t>(t.numel()) * st::dtype_size(t.dtype));
      total += t.data.size();
    }
    SPIKENERF_FUZZ_CHECK(total <= bytes.size());
    const st::File g = st::parse(st::serialize(f), "roundtrip.safetensors");
    SPIKENERF_FUZZ_CHECK(g.metadata == f.metadata);
    SPIKENERF_FUZZ_CHECK(g.tensors.size() == f.tensors.size());
    for (const auto& [name, t] : f.tensors) {
      const auto& u = g.at(name, "roundtrip");
      SPIKENERF_FUZZ_CHECK(u.dtype == t.dtype && u.shape == t.shape && u.data == t.data);
    }
  });
  return 0;
}
