// Program-file loader (.snp): arbitrary bytes → parse_program, once as given and once with the
// CRC recomputed so the fuzzer reaches the section and semantic validation behind it. An
// accepted program must round-trip through the writer byte for byte, and (when it is small
// enough to run quickly) execute on golden: a validated program needs no further range checks.
#include "compiler/isa/program_io.hpp"
#include "compiler/isa/random_program.hpp"
#include "sim/golden/golden_backend.hpp"
#include "tests/fuzz/fuzz_common.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

uint64_t work_estimate(const spikenerf::isa::Network& n, uint32_t T) {
  uint64_t w = 0;
  for (const auto& d : n.layers) w += uint64_t{d.n_out} * (d.fan_in() + 1);
  return w * (T + 1) + n.code.size() * (T + 1);
}

void check_accepted(const spikenerf::isa::Program& p, const std::string& bytes) {
  namespace isa = spikenerf::isa;
  const std::string again = isa::serialize_program(p);
  const isa::Program q = isa::parse_program(again, "roundtrip.snp");
  SPIKENERF_FUZZ_CHECK(isa::serialize_program(q) == again);
  (void)bytes;
  const uint32_t T = p.meta.value("T", 0u), t_temp = p.meta.value("t_temp", 0u);
  for (size_t k = 0; k < p.nets.size(); ++k) {
    const auto& n = p.nets[k];
    // Run only the canonical loop (docs/isa.md): a valid but arbitrary jump pattern can take
    // up to golden's 2^26-instruction guard, which is an Error but far too slow per input.
    uint32_t el = 0, en = 0;
    for (const auto& in : n.code)
      if (in.op == isa::Op::ETS) el = in.a, en = in.b;
    const auto L = static_cast<uint32_t>(n.layers.size());
    if (t_temp < 1 || t_temp > T || n.code != isa::canonical_code(L, T, t_temp, el, en)) continue;
    if (work_estimate(n, T) > 200000) continue;
    spikenerf::sim::GoldenCore core(n);
    spikenerf::sim::FixedBatch b;
    b.net = static_cast<int>(k);
    b.n_rays = 2;
    b.samples_per_ray = 2;
    b.n_inputs = static_cast<int>(n.consts.n_inputs);
    for (int s = 0; s < 4; ++s) {
      for (uint32_t i = 0; i < n.consts.n_inputs; ++i)
        b.in.push_back(static_cast<spikenerf::num::Rate>(spikenerf::num::hash(1, s, i, 0) >> 1) * (i % 2 ? -1 : 1));
      b.delta.push_back(static_cast<spikenerf::num::Delta>(1000 * s));
      b.sample_id.push_back(static_cast<uint32_t>(s));
    }
    spikenerf::sim::Counters c;
    core.run(b, c);
    SPIKENERF_FUZZ_CHECK(c.samples == 4);
  }
}

}  // namespace

// SPIKENERF_WRITE_SEEDS=DIR fuzz_program: writes the seed corpus (serialized random programs,
// docs: tests/fuzz/make_seeds.py) into DIR and exits.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("SPIKENERF_WRITE_SEEDS")) {
    for (uint64_t seed = 1; seed <= 6; ++seed) {
      spikenerf::isa::RandomProgramOptions o;
      o.max_width = 6;
      o.max_T = 6;
      o.max_if_layers = 2;
      spikenerf::isa::save_program(std::string(dir) + "/random_" + std::to_string(seed) + ".snp",
                                   spikenerf::isa::random_program(seed, o));
    }
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace isa = spikenerf::isa;
  std::string bytes(reinterpret_cast<const char*>(data), size);
  spikenerf::fuzz::only_spikenerf_errors("program", [&] { check_accepted(isa::parse_program(bytes, "fuzz.snp"), bytes); });
  if (size >= isa::kHeaderBytes) {
    const uint32_t c = isa::crc32(std::string_view(bytes).substr(isa::kHeaderBytes));
    for (int i = 0; i < 4; ++i) bytes[16 + static_cast<size_t>(i)] = static_cast<char>((c >> (8 * i)) & 0xff);
    spikenerf::fuzz::only_spikenerf_errors("program", [&] { check_accepted(isa::parse_program(bytes, "fuzz.snp"), bytes); });
  }
  return 0;
}
