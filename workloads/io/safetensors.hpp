#pragma once
// safetensors: 8-byte little-endian header length N, N bytes of JSON header, then raw tensor
// bytes. The reader enforces what the reference parser (huggingface/safetensors) does:
// header length bounds, a header that starts with '{', known dtypes, shape x dtype-size
// without overflow, offsets inside the data, no overlap, data covered exactly, no duplicate
// keys. Every rejection names the file and what was wrong.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace spikenerf::safetensors {

enum class DType { F32, F64, I16, I32, I64, U8, U32 };
const char* dtype_name(DType d);
size_t dtype_size(DType d);

struct Tensor {
  DType dtype = DType::F32;
  std::vector<int64_t> shape;
  std::vector<uint8_t> data;  // little-endian raw bytes, exactly numel * dtype_size

  int64_t numel() const;
  // Typed views; they check the dtype and throw with `name` in the message otherwise.
  std::vector<float> as_f32(const std::string& name) const;
  std::vector<double> as_f64(const std::string& name) const;
  static Tensor from_f32(std::vector<int64_t> shape, const std::vector<float>& v);
  static Tensor from_f64(std::vector<int64_t> shape, const std::vector<double>& v);
  static Tensor from_i32(std::vector<int64_t> shape, const std::vector<int32_t>& v);
  static Tensor from_i16(std::vector<int64_t> shape, const std::vector<int16_t>& v);
};

struct File {
  std::map<std::string, std::string> metadata;  // "__metadata__": string -> string
  std::map<std::string, Tensor> tensors;

  const Tensor& at(const std::string& name, const std::string& path) const;
};

// Largest accepted header (the reference parser uses 100 MB).
constexpr uint64_t kMaxHeader = 100u * 1000u * 1000u;

File parse(const std::string& bytes, const std::string& path);  // `path` only for messages
File read(const std::string& path);
std::string serialize(const File& f);
void write(const std::string& path, const File& f);  // atomic

}  // namespace spikenerf::safetensors
