#include "arch/src/spec.hpp"
#include "spikenerf_paths.hpp"

#include "arch/src/schema.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace spikenerf::arch {

const char* to_string(Kind k) { return k == Kind::SNN ? "snn" : "ann"; }
const char* to_string(Topology t) {
  switch (t) {
    case Topology::CROSSBAR: return "crossbar";
    case Topology::RING: return "ring";
    case Topology::MESH: return "mesh";
  }
  return "?";
}

const char* to_string(Dataflow d) { return d == Dataflow::EVENT ? "event" : "time_batched"; }

static uint32_t mesh_side(uint32_t cores) {
  uint32_t s = 1;
  while (s * s < cores) ++s;
  return s;
}

uint32_t broadcast_hops_from(Topology t, uint32_t cores, uint32_t src) {
  if (cores <= 1) return 1;  // the core's own port into its consumers still takes one hop
  switch (t) {
    case Topology::CROSSBAR: return 1;
    case Topology::RING: return cores - 1;  // unidirectional ring: src+1, ..., src-1
    case Topology::MESH: {
      const uint32_t s = mesh_side(cores);
      const auto dist = [s](uint32_t a, uint32_t b) {
        const uint32_t ax = a % s, ay = a / s, bx = b % s, by = b / s;
        return (ax > bx ? ax - bx : bx - ax) + (ay > by ? ay - by : by - ay);
      };
      uint32_t h = 1;
      for (uint32_t d = 0; d < cores; ++d) h = std::max(h, dist(src, d));
      return h;
    }
  }
  return 1;
}

uint32_t broadcast_hops(Topology t, uint32_t cores) {
  uint32_t h = 1;
  for (uint32_t c = 0; c < std::max<uint32_t>(cores, 1); ++c) h = std::max(h, broadcast_hops_from(t, cores, c));
  return h;
}

uint32_t broadcast_links(Topology t, uint32_t cores) {
  if (cores <= 1) return 1;
  switch (t) {
    case Topology::CROSSBAR: return 1;  // one traversal of the crossbar, fan-out by wire
    case Topology::RING: return cores - 1;
    case Topology::MESH: return cores - 1;  // a spanning tree of the mesh
  }
  return 1;
}

std::string source_dir() {
  return SPIKENERF_SOURCE_DIR;
}

static void parse_sram(schema::Map m, SramSpec& s) {
  s.size_bytes = m.size_bytes("size");
  s.width_bits = static_cast<uint32_t>(m.count("width_bits", 1, 4096));
  s.banks = static_cast<uint32_t>(m.count("banks", 1, 256));
  s.ports = static_cast<uint32_t>(m.count("ports", 1, 2));
  if (s.size_bytes * 8 < s.row_bits())
    fail("{}: {}: {} B is smaller than one row ({} banks × {} bits = {} bits)", m.file(), m.path("size"),
         s.size_bytes, s.banks, s.width_bits, s.row_bits());
  if ((s.size_bytes * 8) % s.row_bits() != 0)
    fail("{}: {}: {} B is not a whole number of rows of {} bits", m.file(), m.path("size"), s.size_bytes,
         s.row_bits());
  m.done();
}

ArchSpec parse_arch(const std::string& text, const std::string& name) {
  YAML::Node holder;
  schema::Map r = schema::root(text, name, holder);
  ArchSpec a;
  a.name = r.str("name");
  const std::string kind = r.str("kind");
  if (kind == "snn") a.kind = Kind::SNN;
  else if (kind == "ann") a.kind = Kind::ANN;
  else fail("{}: kind: expected snn or ann, got '{}'", name, kind);
  a.tech_node = r.str("tech_node");
  if (a.tech_node.empty()) fail("{}: tech_node: must not be empty", name);
  a.clock_hz = r.freq_hz("clock");
  {
    schema::Map b = r.map("bit_widths");
    a.weight_bits = static_cast<uint32_t>(b.count("weight_bits", 2, 16));
    a.vmem_bits = static_cast<uint32_t>(b.count("vmem_bits", 8, 32));
    b.done();
  }
  parse_sram(r.map("weight_sram"), a.weight_sram);
  parse_sram(r.map("vmem_sram"), a.vmem_sram);
  if (a.weight_sram.width_bits < a.weight_bits)
    fail("{}: weight_sram.width_bits: {} is narrower than one weight ({} bits)", name, a.weight_sram.width_bits,
         a.weight_bits);
  if (a.vmem_sram.width_bits < a.vmem_bits)
    fail("{}: vmem_sram.width_bits: {} is narrower than one membrane potential ({} bits)", name,
         a.vmem_sram.width_bits, a.vmem_bits);

  const char* snn_keys[] = {"cores", "lanes_per_core", "spike_fifo", "packet", "router", "encoder", "ets", "dataflow",
                            "time_batch"};
  if (a.kind == Kind::SNN) {
    if (r.has("mac_array")) fail("{}: mac_array: only valid for kind: ann", name);
    a.cores = static_cast<uint32_t>(r.count("cores", 1, 1024));
    a.lanes_per_core = static_cast<uint32_t>(r.count("lanes_per_core", 1, 4096));
    {
      schema::Map f = r.map("spike_fifo");
      a.spike_fifo.depth = static_cast<uint32_t>(f.count("depth", 1, 1 << 20));
      f.done();
    }
    // A chunk writes up to lanes_per_core spikes at once (docs/architecture.md, spike FIFO).
    if (a.spike_fifo.depth < a.lanes_per_core)
      fail("{}: spike_fifo.depth: {} is smaller than lanes_per_core ({}); one chunk's spikes must fit", name,
           a.spike_fifo.depth, a.lanes_per_core);
    {
      schema::Map pk = r.map("packet");
      a.packet.samples = static_cast<uint32_t>(pk.count("samples", 1, 1 << 20));
      pk.done();
    }
    {
      schema::Map ro = r.map("router");
      const std::string t = ro.str("topology");
      if (t == "crossbar") a.router.topology = Topology::CROSSBAR;
      else if (t == "ring") a.router.topology = Topology::RING;
      else if (t == "mesh") a.router.topology = Topology::MESH;
      else fail("{}: router.topology: expected crossbar, ring or mesh, got '{}'", name, t);
      a.router.hop_cycles = static_cast<uint32_t>(ro.count("hop_cycles", 1, 64));
      ro.done();
    }
    {
      schema::Map e = r.map("encoder");
      a.encoder.lanes = static_cast<uint32_t>(e.count("lanes", 1, 4096));
      e.done();
    }
    {
      schema::Map e = r.map("ets");
      a.ets.lanes = static_cast<uint32_t>(e.count("lanes", 1, 4096));
      e.done();
    }
    // Optional; absent means event (every existing config and its hash unchanged).
    const std::string df = r.has("dataflow") ? r.str("dataflow") : "event";
    if (df == "event") a.dataflow = Dataflow::EVENT;
    else if (df == "time_batched") a.dataflow = Dataflow::TIME_BATCHED;
    else fail("{}: dataflow: expected event or time_batched, got '{}'", name, df);
    if (a.dataflow == Dataflow::TIME_BATCHED) {
      schema::Map tb = r.map("time_batch");
      a.time_batch.time_window = static_cast<uint32_t>(tb.count("time_window", 1, 8191));
      a.time_batch.sample_batch = static_cast<uint32_t>(tb.count("sample_batch", 1, 8191));
      a.time_batch.psum_entries = static_cast<uint32_t>(tb.count("psum_entries", 1, 1 << 16));
      a.time_batch.spike_buffer_bytes = tb.size_bytes("spike_buffer");
      if (tb.has("parallel_steps"))
        a.time_batch.parallel_steps = static_cast<uint32_t>(tb.count("parallel_steps", 1, a.time_batch.time_window));
      if (tb.has("update_units"))
        a.time_batch.update_units = static_cast<uint32_t>(tb.count("update_units", 1, a.time_batch.sample_batch));
      tb.done();
      // One cycle's Pu updates write their spikes into the FIFO at once (docs/architecture.md,
      // "Parallel steps").
      if (a.spike_fifo.depth < uint64_t{a.lanes_per_core} * a.time_batch.update_units)
        fail("{}: spike_fifo.depth: {} is smaller than lanes_per_core × time_batch.update_units ({}); one cycle's "
             "spikes must fit",
             name, a.spike_fifo.depth, uint64_t{a.lanes_per_core} * a.time_batch.update_units);
    } else if (r.has("time_batch")) {
      fail("{}: time_batch: only valid with dataflow: time_batched", name);
    }
  } else {
    for (const char* k : snn_keys)
      if (r.has(k)) fail("{}: {}: only valid for kind: snn", name, k);
    schema::Map m = r.map("mac_array");
    MacArraySpec mac;
    mac.rows = static_cast<uint32_t>(m.count("rows", 1, 4096));
    mac.cols = static_cast<uint32_t>(m.count("cols", 1, 4096));
    m.done();
    a.mac_array = mac;
  }
  r.done();
  return a;
}

ArchSpec load_arch(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail("{}: cannot open architecture spec", path);
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_arch(ss.str(), path);
}

ArchSpec load_arch_named(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos || name_or_path.find(".yaml") != std::string::npos)
    return load_arch(name_or_path);
  return load_arch(source_dir() + "/arch/configs/" + name_or_path + ".yaml");
}

std::string iso_area_ann(const ArchSpec& snn) {
  const std::string pair = "ann_" + snn.name;
  return std::ifstream(source_dir() + "/arch/configs/" + pair + ".yaml") ? pair : "ann_baseline";
}

std::string canonical_text(const ArchSpec& a) {
  std::string s;
  auto kv = [&](const char* k, const std::string& v) { s += std::string(k) + "=" + v + "\n"; };
  auto n = [&](const char* k, uint64_t v) { kv(k, std::to_string(v)); };
  auto sram = [&](const std::string& p, const SramSpec& m) {
    n((p + ".size_bytes").c_str(), m.size_bytes);
    n((p + ".width_bits").c_str(), m.width_bits);
    n((p + ".banks").c_str(), m.banks);
    n((p + ".ports").c_str(), m.ports);
  };
  kv("spikenerf_arch", "1");
  kv("name", a.name);
  kv("kind", to_string(a.kind));
  kv("tech_node", a.tech_node);
  n("clock_hz", a.clock_hz);
  n("weight_bits", a.weight_bits);
  n("vmem_bits", a.vmem_bits);
  sram("weight_sram", a.weight_sram);
  sram("vmem_sram", a.vmem_sram);
  if (a.kind == Kind::SNN) {
    n("cores", a.cores);
    n("lanes_per_core", a.lanes_per_core);
    n("spike_fifo.depth", a.spike_fifo.depth);
    n("packet.samples", a.packet.samples);
    kv("router.topology", to_string(a.router.topology));
    n("router.hop_cycles", a.router.hop_cycles);
    n("encoder.lanes", a.encoder.lanes);
    n("ets.lanes", a.ets.lanes);
    if (a.dataflow != Dataflow::EVENT) {  // event adds no line: existing hashes stay
      kv("dataflow", to_string(a.dataflow));
      n("time_batch.time_window", a.time_batch.time_window);
      n("time_batch.sample_batch", a.time_batch.sample_batch);
      n("time_batch.psum_entries", a.time_batch.psum_entries);
      n("time_batch.spike_buffer_bytes", a.time_batch.spike_buffer_bytes);
      // P = 1 is today's machine: no line, so its hash stays.
      if (a.time_batch.parallel_steps > 1) n("time_batch.parallel_steps", a.time_batch.parallel_steps);
      if (a.time_batch.update_units > 1) n("time_batch.update_units", a.time_batch.update_units);
    }
  } else {
    n("mac_array.rows", a.mac_array->rows);
    n("mac_array.cols", a.mac_array->cols);
  }
  return s;
}

uint64_t fnv1a64(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

uint64_t arch_hash(const ArchSpec& a) { return fnv1a64(canonical_text(a)); }

}  // namespace spikenerf::arch
