// safetensors reader: round trip and every rejection of docs/robustness.md.
#include "workloads/io/error.hpp"
#include "workloads/io/safetensors.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

using namespace spikenerf;
namespace st = spikenerf::safetensors;

namespace {

std::string with_length(uint64_t n, const std::string& rest) {
  std::string out(8, '\0');
  for (int i = 0; i < 8; ++i) out[static_cast<size_t>(i)] = static_cast<char>((n >> (8 * i)) & 0xff);
  return out + rest;
}
std::string file_of(const std::string& header, size_t data_bytes) {
  return with_length(header.size(), header) + std::string(data_bytes, '\x01');
}
std::string rejection(const std::string& bytes) {
  try {
    st::parse(bytes, "m.safetensors");
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("m.safetensors", 0), 0u) << m;  // names the file first
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    return m;
  }
  ADD_FAILURE() << "accepted";
  return "";
}
#define EXPECT_REJECTS(bytes, what) EXPECT_NE(rejection(bytes).find(what), std::string::npos) << rejection(bytes)

}  // namespace

TEST(Safetensors, RoundTrip) {
  st::File f;
  f.metadata["arch"] = "tiny";
  f.tensors["w"] = st::Tensor::from_f32({2, 3}, {1, 2, 3, 4, 5, 6});
  f.tensors["b"] = st::Tensor::from_i16({3}, {-1, 0, 7});
  const auto bytes = st::serialize(f);
  const auto g = st::parse(bytes, "x");
  EXPECT_EQ(g.metadata.at("arch"), "tiny");
  EXPECT_EQ(g.at("w", "x").as_f32("w"), (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(g.at("w", "x").shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(g.at("b", "x").data, f.tensors["b"].data);
  EXPECT_THROW(g.at("missing", "x"), Error);
  EXPECT_THROW(g.at("b", "x").as_f32("b"), Error);
}

TEST(Safetensors, RejectsBadHeaderLengths) {
  EXPECT_REJECTS(with_length(0, "{}"), "header length 0 out of bounds");
  EXPECT_REJECTS(std::string(7, '\0'), "shorter than the 8-byte header length");
  EXPECT_REJECTS(with_length(7, "{}"), "header length 7 runs past the end");
  EXPECT_REJECTS(with_length(UINT64_MAX, "{}"), "out of bounds");
  EXPECT_REJECTS(with_length(st::kMaxHeader + 1, "{}"), "out of bounds");
}

TEST(Safetensors, RejectsHeaderNotAnObject) {
  EXPECT_REJECTS(file_of("[1, 2]", 0), "header must begin with '{'");
  EXPECT_REJECTS(file_of(" {}", 0), "header must begin with '{'");
  EXPECT_REJECTS(file_of("{\"a\": ", 0), "not valid JSON");
  EXPECT_REJECTS(file_of("{\"a\": 1}", 0), "tensor 'a': expected {dtype, shape, data_offsets[2]}");
}

TEST(Safetensors, RejectsOverlapAndGap) {
  EXPECT_REJECTS(file_of(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
                         R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})", 12),
                 "overlaps");
  EXPECT_REJECTS(file_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                         R"("b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]}})", 12),
                 "leaves a gap");
  // Trailing bytes nobody owns.
  EXPECT_REJECTS(file_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", 8), "tensors cover 4 of 8");
  // Offsets past the data, and a span that does not match the shape.
  EXPECT_REJECTS(file_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", 2), "outside the 2 data bytes");
  EXPECT_REJECTS(file_of(R"({"a":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", 8), "shape and dtype need 12");
}

TEST(Safetensors, RejectsShapeOverflowAndBadEntries) {
  EXPECT_REJECTS(file_of(R"({"a":{"dtype":"F32","shape":[4294967296,4294967296,16],"data_offsets":[0,4]}})", 4),
                 "overflows");
  EXPECT_REJECTS(file_of(R"({"a":{"dtype":"F64","shape":[4611686018427387904],"data_offsets":[0,8]}})", 8),
                 "shape x dtype size overflows");
  EXPECT_REJECTS(file_of(R"({"a":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", 4), "non-negative");
  EXPECT_REJECTS(file_of(R"({"a":{"dtype":"BF17","shape":[1],"data_offsets":[0,4]}})", 4), "unsupported dtype 'BF17'");
}

TEST(Safetensors, RejectsDuplicateKeys) {
  EXPECT_REJECTS(file_of(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                         R"("a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", 8),
                 "duplicate key 'a'");
  EXPECT_REJECTS(file_of(R"({"__metadata__":{"k":"1","k":"2"}})", 0), "duplicate key 'k'");
  EXPECT_REJECTS(file_of(R"({"__metadata__":{"k":1}})", 0), "__metadata__.k must be a string");
}
