#pragma once
// Architecture spec of the SNPU (docs/architecture.md) and of the ANN baseline, parsed once
// from YAML (arch/configs/*.yaml), validated, and never changed afterwards.
//
// Schema style (one style, no exceptions):
//  - keys are snake_case; unknown keys are rejected with their key path;
//  - a quantity with a physical unit is a string "<number> <unit>": sizes in B|KiB|MiB|GiB
//    ("64 KiB"), the clock in Hz|kHz|MHz|GHz ("500 MHz"); a bare number there is rejected as
//    "missing unit";
//  - counts (cores, lanes, banks, ports, depths, bits) are plain integers, and their key says
//    what they count (`width_bits`, `lanes_per_core`).
#include <cstdint>
#include <optional>
#include <string>

namespace spikenerf::arch {

enum class Kind { SNN, ANN };
enum class Topology { CROSSBAR, RING, MESH };

struct SramSpec {
  uint64_t size_bytes = 0;  // per core
  uint32_t width_bits = 0;  // per bank, per access
  uint32_t banks = 1;
  uint32_t ports = 1;       // 1: read or write per cycle per bank; 2: read and write
  uint64_t row_bits() const { return uint64_t{width_bits} * banks; }  // one access of all banks
  uint64_t rows() const { return size_bytes * 8 / row_bits(); }
  uint64_t bank_bytes() const { return size_bytes / banks; }
};

struct SpikeFifoSpec {
  uint32_t depth = 0;  // entries (spike addresses) per core
};

// The packet memory: per-sample inputs, δ, t_act and the continue mask of one hardware packet.
// A batch larger than `samples` runs as several hardware packets of whole rays, each executing
// the program once (docs/architecture.md, "Packets").
struct PacketSpec {
  uint32_t samples = 1024;  // samples the packet memory holds
};

struct RouterSpec {
  Topology topology = Topology::RING;
  uint32_t hop_cycles = 1;
};

struct EncoderSpec {
  uint32_t lanes = 1;  // inputs encoded per cycle
};

struct EtsSpec {
  uint32_t lanes = 1;  // rays decided in parallel (samples of one ray are sequential)
};

// The SNN loop order (docs/architecture.md, "Dataflows"). `event`: per sample, per step, per
// spike a weight-row chunk fetch. `time_batched`: a layer runs `time_window` steps ×
// `sample_batch` samples at a time, one weight-row chunk in the lane registers serving every
// (step, sample) that spiked on the row.
enum class Dataflow { EVENT, TIME_BATCHED };

struct TimeBatchSpec {
  uint32_t time_window = 1;   // W: steps of a layer run back to back
  uint32_t sample_batch = 1;  // B: samples sharing one weight-row chunk load
  uint32_t psum_entries = 1;  // 32-bit psum registers per lane (needs W·B)
  uint64_t spike_buffer_bytes = 0;  // spike-vector memory (needs W × the packet's vectors of one step)
  // P: adders per lane, one per window slot of a group of P consecutive slots (Parallel Time
  // Batching): a row's adds for the P steps of one sample land in one cycle (independent psums;
  // docs/architecture.md, "Parallel steps"). 1..W; optional, 1 (absent) is the machine without.
  uint32_t parallel_steps = 1;
  // Pu: neuron-update units per lane, each on a different sample of the same step (independent
  // membranes): a step's S updates take ceil(S / Pu) cycles. 1..B; optional, 1 when absent.
  uint32_t update_units = 1;
};

struct MacArraySpec {
  uint32_t rows = 0;  // samples in flight (weight reuse)
  uint32_t cols = 0;  // output neurons in flight
};

struct ArchSpec {
  std::string name;
  Kind kind = Kind::SNN;
  std::string tech_node;    // names arch/energy/<tech_node>.yaml
  uint64_t clock_hz = 0;
  uint32_t weight_bits = 16;
  uint32_t vmem_bits = 32;
  SramSpec weight_sram;
  SramSpec vmem_sram;       // SNN: membrane potentials; ANN: activation buffer
  // SNN only (absent for kind: ann).
  uint32_t cores = 0;
  uint32_t lanes_per_core = 0;
  SpikeFifoSpec spike_fifo;
  PacketSpec packet;
  RouterSpec router;
  EncoderSpec encoder;
  EtsSpec ets;
  Dataflow dataflow = Dataflow::EVENT;
  TimeBatchSpec time_batch;  // only with dataflow == TIME_BATCHED
  // ANN only.
  std::optional<MacArraySpec> mac_array;
};

// Parses and validates; `name` is the file name or "<text>" used in error messages.
ArchSpec parse_arch(const std::string& text, const std::string& name);
ArchSpec load_arch(const std::string& path);
// `name_or_path`: a file path, or a config name resolved in arch/configs/ of the source tree.
ArchSpec load_arch_named(const std::string& name_or_path);

// The ANN baseline of equal area to an SNN spec: arch/configs/ann_<name>.yaml when it exists
// (ann_default, ann_large), else ann_baseline.
std::string iso_area_ann(const ArchSpec& snn);

// The canonical text: one `key=value` line per field in a fixed order, integers in decimal,
// enums lower case. Two specs are the same architecture iff their canonical texts are equal.
std::string canonical_text(const ArchSpec& a);
// FNV-1a 64 of canonical_text (recorded in the program file header, docs/isa.md).
uint64_t arch_hash(const ArchSpec& a);
uint64_t fnv1a64(const std::string& bytes);

const char* to_string(Kind k);
const char* to_string(Topology t);
const char* to_string(Dataflow d);

// Hops a spike takes to reach every core (router latency of the last spike, in hops), over
// all sources: the largest broadcast_hops_from.
uint32_t broadcast_hops(Topology t, uint32_t cores);
// Hops from core `src` to the farthest other core (its broadcast path's length): 1 on a
// crossbar or with one core (its own port), (d - src) mod cores on the unidirectional ring,
// the XY (Manhattan) distance on the mesh (core d at x = d mod s, y = d / s, s = ceil(sqrt)).
uint32_t broadcast_hops_from(Topology t, uint32_t cores, uint32_t src);
// Links a broadcast spike traverses in total (router energy per spike, in hops).
uint32_t broadcast_links(Topology t, uint32_t cores);

// Source-tree folder of the shipped configs and energy tables.
std::string source_dir();

}  // namespace spikenerf::arch
