// Architecture YAML parser: arbitrary text → parse_arch. An accepted spec must have a
// canonical text and hash, and its derived sizes must not divide by zero.
#include "arch/src/spec.hpp"
#include "tests/fuzz/fuzz_common.hpp"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace arch = spikenerf::arch;
  const std::string text(reinterpret_cast<const char*>(data), size);
  spikenerf::fuzz::only_spikenerf_errors("arch", [&] {
    const arch::ArchSpec a = arch::parse_arch(text, "fuzz.yaml");
    SPIKENERF_FUZZ_CHECK(!arch::canonical_text(a).empty());
    (void)arch::arch_hash(a);
    for (const auto* s : {&a.weight_sram, &a.vmem_sram}) {
      SPIKENERF_FUZZ_CHECK(s->row_bits() > 0 && s->banks > 0);
      (void)s->rows();
      (void)s->bank_bytes();
    }
    if (a.kind == arch::Kind::SNN) (void)arch::broadcast_hops(a.router.topology, a.cores);
  });
  return 0;
}
