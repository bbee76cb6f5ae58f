// Bad input (issue 9): every reader rejects malformed bytes with one spikenerf::Error that
// names the file and what was wrong, and never anything else. Besides the named classes of
// docs/robustness.md, each reader gets a deterministic mutation sweep (every truncation, byte
// flips) so that the sanitizer build checks them for out-of-bounds reads on every CI run.
#include "arch/src/spec.hpp"
#include "compiler/isa/program_io.hpp"
#include "compiler/isa/random_program.hpp"
#include "tests/robustness/helpers.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/safetensors.hpp"
#include "spikenerf_paths.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>

using namespace spikenerf;
using robust::error_of;
namespace st = spikenerf::safetensors;

namespace {

std::string le64(uint64_t n) {
  std::string s(8, '\0');
  for (int i = 0; i < 8; ++i) s[static_cast<size_t>(i)] = static_cast<char>((n >> (8 * i)) & 0xff);
  return s;
}
std::string with_header(const std::string& header, const std::string& data = "") {
  return le64(header.size()) + header + data;
}

// `f(bytes)` must either accept or throw spikenerf::Error; returns how many it rejected.
template <typename F>
size_t only_errors(const std::vector<std::string>& inputs, F&& f) {
  size_t rejected = 0;
  for (size_t k = 0; k < inputs.size(); ++k) {
    try {
      f(inputs[k]);
    } catch (const Error&) {
      ++rejected;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "input " << k << ": non-spikenerf exception: " << e.what();
    }
  }
  return rejected;
}

std::vector<std::string> truncations(const std::string& s) {
  std::vector<std::string> v;
  for (size_t n = 0; n < s.size(); ++n) v.push_back(s.substr(0, n));
  return v;
}

// Every byte xor-ed with a few masks (deterministic).
std::vector<std::string> flips(const std::string& s, size_t stride = 1) {
  std::vector<std::string> v;
  for (size_t i = 0; i < s.size(); i += stride)
    for (uint8_t m : {0x01, 0x80, 0xff}) {
      std::string t = s;
      t[i] = static_cast<char>(static_cast<uint8_t>(t[i]) ^ m);
      v.push_back(t);
    }
  return v;
}

st::File small_file() {
  st::File f;
  f.metadata["format"] = "spikenerf";
  f.tensors["a"] = st::Tensor::from_f32({2, 3}, {1, 2, 3, 4, 5, 6});
  f.tensors["b"] = st::Tensor::from_i16({3}, {-1, 0, 1});
  return f;
}

}  // namespace

// ---- safetensors: the classes the reference parser rejects ----

TEST(SafetensorsBadInput, HeaderLengthBounds) {
  // 0 bytes of header, a file too short to hold the 8-byte length (7 bytes), 2^64 − 1, and one
  // byte over the 100 MB limit.
  EXPECT_NE(error_of([] { st::parse(le64(0), "f.st"); }).find("header length 0 out of bounds"), std::string::npos);
  EXPECT_NE(error_of([] { st::parse(std::string(7, '\x02'), "f.st"); }).find("shorter than the 8-byte header"),
            std::string::npos);
  EXPECT_NE(error_of([] { st::parse(le64(std::numeric_limits<uint64_t>::max()) + "{}", "f.st"); })
                .find("out of bounds"),
            std::string::npos);
  EXPECT_NE(error_of([] { st::parse(le64(st::kMaxHeader + 1) + "{}", "f.st"); }).find("out of bounds"),
            std::string::npos);
  // A length that runs past the end, with a valid-looking header.
  EXPECT_NE(error_of([] { st::parse(le64(3) + "{}", "f.st"); }).find("runs past the end"), std::string::npos);
  // The error names the file.
  EXPECT_EQ(error_of([] { st::parse(le64(0), "dir/model.safetensors"); }).rfind("dir/model.safetensors: ", 0), 0u);
}

TEST(SafetensorsBadInput, HeaderMustBeginWithBrace) {
  EXPECT_NE(error_of([] { st::parse(with_header(" {}"), "f.st"); }).find("must begin with '{'"), std::string::npos);
  EXPECT_NE(error_of([] { st::parse(with_header("[]"), "f.st"); }).find("must begin with '{'"), std::string::npos);
  EXPECT_NE(error_of([] { st::parse(with_header("{\"a\":"), "f.st"); }).find("not valid JSON"), std::string::npos);
}

TEST(SafetensorsBadInput, OffsetsInsideNoOverlapNoGapExactCover) {
  const auto t = [](const char* name, int b, int e) {
    return fmt::format("\"{}\":{{\"dtype\":\"U8\",\"shape\":[{}],\"data_offsets\":[{},{}]}}", name, e - b, b, e);
  };
  // Past the end of the data.
  EXPECT_NE(error_of([&] { st::parse(with_header("{" + t("a", 0, 5) + "}", "abcd"), "f.st"); }).find("outside the 4 data bytes"),
            std::string::npos);
  // Overlap.
  EXPECT_NE(error_of([&] { st::parse(with_header("{" + t("a", 0, 2) + "," + t("b", 1, 3) + "}", "abc"), "f.st"); })
                .find("overlaps"),
            std::string::npos);
  // A gap.
  EXPECT_NE(error_of([&] { st::parse(with_header("{" + t("a", 0, 1) + "," + t("b", 2, 3) + "}", "abc"), "f.st"); })
                .find("leaves a gap"),
            std::string::npos);
  // Trailing bytes no tensor covers.
  EXPECT_NE(error_of([&] { st::parse(with_header("{" + t("a", 0, 2) + "}", "abc"), "f.st"); }).find("cover 2 of 3"),
            std::string::npos);
  // begin > end.
  EXPECT_NE(error_of([&] {
              st::parse(with_header("{\"a\":{\"dtype\":\"U8\",\"shape\":[0],\"data_offsets\":[2,1]}}", "ab"), "f.st");
            }).find("outside"),
            std::string::npos);
  // Negative offsets.
  EXPECT_NE(error_of([&] {
              st::parse(with_header("{\"a\":{\"dtype\":\"U8\",\"shape\":[1],\"data_offsets\":[-1,0]}}", "a"), "f.st");
            }).find("non-negative"),
            std::string::npos);
}

TEST(SafetensorsBadInput, ShapeTimesDtypeSizeOverflow) {
  // 2^32 · 2^32 overflows u64; 2^62 · 4 bytes overflows only after the dtype size.
  EXPECT_NE(error_of([] {
              st::parse(with_header("{\"a\":{\"dtype\":\"U8\",\"shape\":[4294967296,4294967296],\"data_offsets\":[0,0]}}"),
                        "f.st");
            }).find("shape product overflows"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              st::parse(with_header("{\"a\":{\"dtype\":\"F32\",\"shape\":[4611686018427387904],\"data_offsets\":[0,0]}}"),
                        "f.st");
            }).find("shape x dtype size overflows"),
            std::string::npos);
  // A shape whose byte count wraps to exactly the span must not be accepted: 2^62 F32 = 2^64 = 0.
  EXPECT_NE(error_of([] {
              st::parse(with_header("{\"a\":{\"dtype\":\"F32\",\"shape\":[2,2305843009213693952],\"data_offsets\":[0,0]}}"),
                        "f.st");
            }).find("overflows"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              st::parse(with_header("{\"a\":{\"dtype\":\"F32\",\"shape\":[-1],\"data_offsets\":[0,0]}}"), "f.st");
            }).find("non-negative"),
            std::string::npos);
}

TEST(SafetensorsBadInput, DuplicateKeys) {
  const std::string e = "{\"dtype\":\"U8\",\"shape\":[0],\"data_offsets\":[0,0]}";
  EXPECT_NE(error_of([&] { st::parse(with_header("{\"a\":" + e + ",\"a\":" + e + "}"), "f.st"); })
                .find("duplicate key 'a'"),
            std::string::npos);
  EXPECT_NE(error_of([&] { st::parse(with_header("{\"__metadata__\":{\"k\":\"1\",\"k\":\"2\"}}"), "f.st"); })
                .find("duplicate key 'k'"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              st::parse(with_header("{\"a\":{\"dtype\":\"U8\",\"dtype\":\"U8\",\"shape\":[0],\"data_offsets\":[0,0]}}"),
                        "f.st");
            }).find("duplicate key 'dtype'"),
            std::string::npos);
  // The same key in two different objects is not a duplicate.
  EXPECT_NO_THROW(st::parse(with_header("{\"__metadata__\":{\"a\":\"x\"},\"a\":" + e + "}"), "f.st"));
}

TEST(SafetensorsBadInput, EveryTruncationIsRejected) {
  const std::string good = st::serialize(small_file());
  ASSERT_NO_THROW(st::parse(good, "good"));
  const auto v = truncations(good);
  EXPECT_EQ(only_errors(v, [](const std::string& b) { st::parse(b, "trunc.st"); }), v.size());
}

TEST(SafetensorsBadInput, ByteFlipsOnlyEverRaiseError) {
  const std::string good = st::serialize(small_file());
  const auto v = flips(good);
  const size_t rejected = only_errors(v, [](const std::string& b) { st::parse(b, "flip.st"); });
  // Flips inside the raw tensor bytes are legal files; flips in the length or the JSON are not.
  EXPECT_GT(rejected, v.size() / 2);
  EXPECT_LT(rejected, v.size());
}

// ---- inputs the fuzzers reported (tests/fuzz), kept as regressions ----

// fuzz_safetensors reported this 76-byte input as a timeout (11 s) on the loaded shared machine;
// it runs in well under a millisecond (the stall was the scheduler, not the reader). Kept so
// the sanitizer build keeps checking it.
TEST(FuzzRegression, SafetensorsTimeoutReportIsRejectedQuickly) {
  const std::string b("\x40\x00\x00\x00\x00\x00\x00\x00\x7b\x22\x77\x22\x3a\x7b\x22\x64\x74\x79\x70\x65\x22\x3a\x22\x31\x38\x34\x2b\x36\x37\x34\x34\x30\x28\x33\x37\x30\x39\x35\x35\x31\x5f\x5f\x6d\x65\x40\x61\x64\x61\x22\x43\x7b\x22\x66\x6f\x72\x6d\x61\x74\x22\x3a\x00\x00\xea\x00\x00\x00\x3f\x00\x00\x40\x40", 71);
  EXPECT_NE(error_of([&] { st::parse(b, "timeout.st"); }).find("runs past the end"), std::string::npos);
}

// fuzz_arch: a map used as a key made yaml-cpp's as<std::string> throw YAML::BadConversion out
// of parse_arch (fixed in arch/src/schema.cpp, Map's constructor).
TEST(FuzzRegression, ArchNonScalarKeyIsAnError) {
  const std::string crash("{, !bit_et{nac_nome2:0ko  \xf8GHz: x, km}}");
  EXPECT_NE(error_of([&] { arch::parse_arch(crash, "crash.yaml"); }).find("crash.yaml"), std::string::npos);
  const std::string m = error_of([] { arch::parse_arch("{a: 1}: x\n", "k.yaml"); });
  EXPECT_NE(m.find("a key must be a plain string"), std::string::npos) << m;
}

// ---- program file (.snp) ----

namespace {
isa::Program small_program(uint64_t seed) {
  isa::RandomProgramOptions o;
  o.max_width = 8;
  o.max_T = 6;
  return isa::random_program(seed, o);
}
// Recomputes the CRC so a mutation reaches the section validation behind it.
std::string fix_crc(std::string b) {
  if (b.size() < isa::kHeaderBytes) return b;
  const uint32_t c = isa::crc32(std::string_view(b).substr(isa::kHeaderBytes));
  for (int i = 0; i < 4; ++i) b[16 + static_cast<size_t>(i)] = static_cast<char>((c >> (8 * i)) & 0xff);
  return b;
}
}  // namespace

TEST(ProgramBadInput, EveryTruncationIsRejected) {
  const std::string good = isa::serialize_program(small_program(7));
  ASSERT_NO_THROW(isa::parse_program(good, "good.snp"));
  auto v = truncations(good);
  EXPECT_EQ(only_errors(v, [](const std::string& b) { isa::parse_program(b, "trunc.snp"); }), v.size());
  // With a correct CRC the truncation must still be caught by the section walk.
  for (auto& s : v) s = fix_crc(s);
  EXPECT_EQ(only_errors(v, [](const std::string& b) { isa::parse_program(b, "trunc.snp"); }), v.size());
}

TEST(ProgramBadInput, ByteFlipsWithValidCrcOnlyEverRaiseError) {
  for (uint64_t seed : {1, 2, 3}) {
    const std::string good = isa::serialize_program(small_program(seed));
    auto v = flips(good, 1 + good.size() / 1500);
    for (auto& s : v) s = fix_crc(s);
    // Accepted mutants (a changed weight, say) must still be valid programs.
    only_errors(v, [](const std::string& b) {
      const isa::Program p = isa::parse_program(b, "flip.snp");
      isa::validate_program(p, "flip.snp");
    });
  }
}

TEST(ProgramBadInput, CrcMismatchNamesTheFile) {
  std::string b = isa::serialize_program(small_program(5));
  b[b.size() - 1] ^= 1;
  const std::string m = error_of([&] { isa::parse_program(b, "bad.snp"); });
  EXPECT_EQ(m.rfind("bad.snp: ", 0), 0u) << m;
  EXPECT_NE(m.find("CRC"), std::string::npos) << m;
}

// ---- architecture YAML ----

TEST(ArchBadInput, TruncationsAndGarbageOnlyEverRaiseError) {
  const std::string good = read_file(std::string(SPIKENERF_SOURCE_DIR) + "/arch/configs/default.yaml");
  ASSERT_NO_THROW(arch::parse_arch(good, "default.yaml"));
  auto v = truncations(good);
  for (const char* g : {"", "\t", "[", "{", "- - -", "name: [", "*alias", "&a [*a]", "!!binary |\n  ###",
                        "cores: 99999999999999999999999", "cores: -1", "clock: 1e400 Hz", "clock: nan GHz",
                        "weight_sram: {size: 18446744073709551615 GiB}", "\xff\xfe\x00"})
    v.push_back(g);
  only_errors(v, [](const std::string& b) { arch::parse_arch(b, "mut.yaml"); });
}

TEST(ArchBadInput, DeepNestingIsAnErrorNotAStackOverflow) {
  // yaml-cpp recurses per nesting level; its depth guard must surface as our Error.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string m = error_of([&] { arch::parse_arch(deep, "deep.yaml"); });
  EXPECT_EQ(m.rfind("deep.yaml", 0), 0u) << m;
}
