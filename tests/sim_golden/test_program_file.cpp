// Every malformed-program case of docs/isa.md gives one clear error naming the file and the
// offset, and never crashes.
#include "compiler/isa/program_io.hpp"
#include "compiler/isa/random_program.hpp"
#include "tiny_programs.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <functional>

namespace spikenerf {
namespace {

using ::testing::HasSubstr;

isa::Program base_program() {
  isa::RandomProgramOptions o;
  o.nets = 1;
  o.max_T = 4;
  return isa::random_program(11, o);
}

void put_u32(std::string& b, size_t off, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[off + i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}
uint32_t get_u32(const std::string& b, size_t off) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<uint8_t>(b[off + i])) << (8 * i);
  return v;
}
void fix_crc(std::string& b) { put_u32(b, 16, isa::crc32(std::string_view(b).substr(24))); }

// Offset of the first section of `type` (its header).
size_t section_at(const std::string& b, isa::Section type) {
  size_t off = 24;
  while (off + 16 <= b.size()) {
    uint64_t size = 0;
    for (int i = 0; i < 8; ++i) size |= uint64_t{static_cast<uint8_t>(b[off + 8 + i])} << (8 * i);
    if (get_u32(b, off) == static_cast<uint32_t>(type)) return off;
    off += 16 + size;
  }
  ADD_FAILURE() << "no section";
  return 0;
}

std::string error_of(const std::string& bytes, std::optional<uint64_t> arch = std::nullopt) {
  try {
    isa::parse_program(bytes, "bad.snp", arch);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

// A program mutated in memory, then written without validation.
std::string mutated(const std::function<void(isa::Program&)>& f) {
  isa::Program p = base_program();
  f(p);
  return isa::serialize_program(p, false);
}

void expect_error(const std::string& err, const std::string& what) {
  EXPECT_THAT(err, HasSubstr("bad.snp: offset ")) << err;
  EXPECT_THAT(err, HasSubstr(what)) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << "one line: " << err;
}

TEST(ProgramFile, ValidFileLoadsAndSavesAtomically) {
  const isa::Program p = base_program();
  const auto dir = std::filesystem::temp_directory_path() / "spikenerf_test_program_file";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "p.snp").string();
  isa::save_program(path, p);
  const isa::Program q = isa::load_program(path, p.arch_hash);
  EXPECT_EQ(isa::serialize_program(q), isa::serialize_program(p));
  EXPECT_EQ(read_file(path).substr(0, 4), "SNPU");
  std::filesystem::remove_all(dir);
}

TEST(ProgramFile, HeaderErrors) {
  const std::string good = isa::serialize_program(base_program());
  std::string b = good;
  b[0] = 'X';
  expect_error(error_of(b), "bad magic");
  b = good;
  put_u32(b, 4, 4);
  expect_error(error_of(b), "unknown version 4 (expected 1, 2 or 3)");
  b = good;
  b[b.size() - 3] ^= 0x10;  // a META byte
  expect_error(error_of(b), "CRC32 mismatch");
  expect_error(error_of(good.substr(0, 10)), "truncated header");
  expect_error(error_of(good.substr(0, good.size() - 5)), "truncated section");
  expect_error(error_of(good.substr(0, 30)), "truncated section header");
  b = good + "xx";
  fix_crc(b);
  expect_error(error_of(b), "trailing bytes");
  expect_error(error_of(good, uint64_t{0x1234}), "architecture mismatch");
  EXPECT_EQ(error_of(good, base_program().arch_hash), "(accepted)");
  EXPECT_EQ(error_of(good), "(accepted)");  // no architecture given: not checked
}

// Signed spikes (issue 13): descriptor word 0 bit 8, written as version 3 only when a layer has
// them; an older version with the bit set, or the bit on an OUT layer, is refused in one line.
TEST(ProgramFile, SignedLayersNeedVersion3) {
  isa::Program p = base_program();
  EXPECT_EQ(get_u32(isa::serialize_program(p), 4), 1u);
  p.nets[0].layers[0].sgn = true;
  const std::string v3 = isa::serialize_program(p);
  EXPECT_EQ(get_u32(v3, 4), 3u);
  const isa::Program q = isa::parse_program(v3, "v3.snp");
  EXPECT_TRUE(q.nets[0].layers[0].sgn);
  EXPECT_FALSE(q.nets[0].layers.back().sgn);
  EXPECT_EQ(isa::serialize_program(q), v3);
  const size_t w0 = section_at(v3, isa::Section::LAYERS) + 16;
  EXPECT_EQ(get_u32(v3, w0), 0x100u);  // kind IF (0) | signed
  std::string b = v3;
  put_u32(b, 4, 2);
  fix_crc(b);
  expect_error(error_of(b), "signed spikes need program format version 3 (the header says 2)");
  expect_error(error_of(mutated([](isa::Program& m) { m.nets[0].layers.back().sgn = true; })),
               "signed spikes on an OUT layer");
}

TEST(ProgramFile, SectionErrors) {
  const std::string good = isa::serialize_program(base_program());
  std::string b = good;
  put_u32(b, section_at(b, isa::Section::BIASES), 9);
  fix_crc(b);
  expect_error(error_of(b), "unknown section type 9");
  b = good;
  put_u32(b, section_at(b, isa::Section::BIASES), static_cast<uint32_t>(isa::Section::WEIGHTS));
  fix_crc(b);
  expect_error(error_of(b), "duplicate WEIGHTS section");
  // Missing: cut the META section (the last one) and decrement n_sections.
  b = good.substr(0, section_at(good, isa::Section::META));
  put_u32(b, 20, get_u32(b, 20) - 1);
  fix_crc(b);
  expect_error(error_of(b), "missing META section");
  b = good;
  put_u32(b, section_at(b, isa::Section::CODE) + 4, 1);  // CODE of a net 1 that has nothing else
  fix_crc(b);
  expect_error(error_of(b), "missing");
  b = good;
  put_u32(b, section_at(b, isa::Section::CODE) + 4, 7);
  fix_crc(b);
  expect_error(error_of(b), "section net 7");
  // Reserved word in CONSTS.
  b = good;
  put_u32(b, section_at(b, isa::Section::CONSTS) + 16 + 28, 1);
  fix_crc(b);
  expect_error(error_of(b), "reserved word");
  // Reserved bits in an instruction.
  b = good;
  const size_t code = section_at(b, isa::Section::CODE) + 16;
  put_u32(b, code, get_u32(b, code) | 1);  // CLR with bit 0
  fix_crc(b);
  expect_error(error_of(b), "reserved bits");
  b = good;
  put_u32(b, code, 0x3Fu << 26);
  fix_crc(b);
  expect_error(error_of(b), "unknown opcode");
  // Reserved bits in an unused segment slot of descriptor 0.
  isa::Program p = base_program();
  p.nets[0].layers[0].src.resize(1);
  b = isa::serialize_program(p);
  const size_t desc = section_at(b, isa::Section::LAYERS) + 16;
  put_u32(b, desc + 4 * 15, 5);
  fix_crc(b);
  expect_error(error_of(b), "unused segment");
  b = good;
  b[section_at(b, isa::Section::META) + 16] = '#';
  fix_crc(b);
  expect_error(error_of(b), "META is not valid JSON");
}

TEST(ProgramFile, SemanticErrors) {
  using isa::Op;
  struct Case {
    const char* what;
    std::function<void(isa::Program&)> f;
  };
  const std::vector<Case> cases = {
      {"LOOP target", [](isa::Program& p) {
         for (auto& in : p.nets[0].code)
           if (in.op == Op::LOOP) in.a = 999;
       }},
      {"LAYER 200 out of range", [](isa::Program& p) {
         for (auto& in : p.nets[0].code)
           if (in.op == Op::LAYER) in.a = 200;
       }},
      {"is not an OUT layer", [](isa::Program& p) { p.nets[0].code.insert(p.nets[0].code.begin() + 1, {Op::ETS, 0, 0}); }},
      {"expected HALT", [](isa::Program& p) { p.nets[0].code.back() = {Op::NOP, 0, 0}; }},
      {"SETT", [](isa::Program& p) { p.nets[0].code[1] = {Op::SETT, 0, 3}; }},
      {"weight address", [](isa::Program& p) { p.nets[0].layers.back().w_off = 100000; }},
      {"bias address", [](isa::Program& p) { p.nets[0].layers.back().b_off = 100000; }},
      {"weight_bits 17 outside [2, 16]", [](isa::Program& p) { p.nets[0].consts.weight_bits = 17; }},
      {"weight_bits 1 outside", [](isa::Program& p) { p.nets[0].consts.weight_bits = 1; }},
      {"vmem_bits 7 outside [8, 32]", [](isa::Program& p) { p.nets[0].consts.vmem_bits = 7; }},
      {"vmem_bits 33", [](isa::Program& p) { p.nets[0].consts.vmem_bits = 33; }},
      {"outside the 4-bit range", [](isa::Program& p) {
         p.nets[0].consts.weight_bits = 4;
         p.nets[0].weights[0] = 8;
       }},
      {"coding 2", [](isa::Program& p) { p.nets[0].consts.coding = static_cast<isa::Coding>(2); }},
      {"thr_exp", [](isa::Program& p) { p.nets[0].layers[0].thr_exp = 31; }},
      {"is not an earlier layer", [](isa::Program& p) {
         p.nets[0].layers[0].src[0] = {isa::SrcKind::LAYER, 0, 0, 1, 0};
       }},
      {"out of range (n_inputs", [](isa::Program& p) {
         p.nets[0].layers[0].src[0] = {isa::SrcKind::INPUT, 0, 0, p.nets[0].consts.n_inputs + 1, 0};
       }},
      {"outputs.sigma", [](isa::Program& p) { p.meta["nets"][0]["outputs"]["sigma"] = {0, 0}; }},
      {"n_inputs must equal", [](isa::Program& p) { p.meta["nets"][0]["n_inputs"] = 99999; }},
      {"lambda", [](isa::Program& p) { p.meta["nets"][0]["groups"][0]["lambda"] = -1.0; }},
      {"field t_temp", [](isa::Program& p) { p.meta["t_temp"] = 0; }},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    expect_error(error_of(mutated(c.f)), c.what);
  }
}

TEST(ProgramFile, FanInAbove65535IsRejected) {
  // Two overlapping input segments of 40000 rows each: fan-in 80000 > 65535.
  test::TinyLayer o{isa::LayerKind::OUT, 4, 0, {test::inputs(0, 40000)}, std::vector<int16_t>(160000, 0), {0, 0, 0, 0}};
  isa::Program p = test::tiny_program(40000, {o}, 1, 1, 0, 0);
  p.nets[0].layers[0].src.push_back({isa::SrcKind::INPUT, 0, 0, 40000, 0});
  expect_error(error_of(isa::serialize_program(p, false)), "fan-in 80000 exceeds 65535");
}

TEST(ProgramFile, RandomCorruptionNeverCrashes) {
  // Flipping any single byte (CRC fixed, so the semantic checks run) must either load a valid
  // program or give an Error; never crash, hang or read out of bounds (ASan build).
  const std::string good = isa::serialize_program(base_program());
  int rejected = 0;
  for (size_t i = 0; i < good.size(); i += 3) {
    std::string b = good;
    b[i] = static_cast<char>(b[i] ^ 0x5A);
    if (i >= 24) fix_crc(b);
    const std::string e = error_of(b);
    if (e != "(accepted)") {
      ++rejected;
      EXPECT_THAT(e, HasSubstr("bad.snp")) << e;
    }
  }
  EXPECT_GT(rejected, 10);
}

}  // namespace
}  // namespace spikenerf
