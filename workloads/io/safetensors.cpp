#include "workloads/io/safetensors.hpp"

#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <limits>
#include <set>

namespace spikenerf::safetensors {
namespace {

struct DTypeInfo {
  DType d;
  const char* name;
  size_t size;
};
constexpr DTypeInfo kDTypes[] = {
    {DType::F32, "F32", 4}, {DType::F64, "F64", 8}, {DType::I16, "I16", 2}, {DType::I32, "I32", 4},
    {DType::I64, "I64", 8}, {DType::U8, "U8", 1},   {DType::U32, "U32", 4},
};

DType dtype_from(const std::string& s, const std::string& where) {
  for (const auto& i : kDTypes)
    if (s == i.name) return i.d;
  fail("{}: unsupported dtype '{}' (expected F32, F64, I16, I32, I64, U8 or U32)", where, s);
}

// nlohmann's parser keeps the last of duplicate keys; the reference parser rejects them.
// A parser callback sees every key as it is read, so duplicates are caught per object.
nlohmann::json parse_header_json(const std::string& text, const std::string& path) {
  std::vector<std::set<std::string>> seen;
  std::string dup;
  auto cb = [&](int depth, nlohmann::json::parse_event_t ev, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    if (ev == E::object_start) {
      seen.resize(static_cast<size_t>(depth) + 2);
      seen[static_cast<size_t>(depth) + 1].clear();
    } else if (ev == E::key) {
      auto& s = seen[static_cast<size_t>(depth)];
      const auto k = parsed.get<std::string>();
      if (!s.insert(k).second && dup.empty()) dup = k;
    }
    return true;
  };
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, cb);
  } catch (const nlohmann::json::exception& e) {
    fail("{}: header is not valid JSON: {}", path, e.what());
  }
  if (!dup.empty()) fail("{}: header has duplicate key '{}'", path, dup);
  return j;
}

}  // namespace

const char* dtype_name(DType d) {
  for (const auto& i : kDTypes)
    if (i.d == d) return i.name;
  return "?";
}
size_t dtype_size(DType d) {
  for (const auto& i : kDTypes)
    if (i.d == d) return i.size;
  return 0;
}

int64_t Tensor::numel() const {
  int64_t n = 1;
  for (auto s : shape) n *= s;
  return n;
}

template <typename T>
static std::vector<T> typed(const Tensor& t, DType want, const std::string& name) {
  if (t.dtype != want)
    fail("{}: dtype is {}, expected {}", name, dtype_name(t.dtype), dtype_name(want));
  std::vector<T> v(t.data.size() / sizeof(T));
  if (!v.empty()) std::memcpy(v.data(), t.data.data(), v.size() * sizeof(T));
  return v;
}
std::vector<float> Tensor::as_f32(const std::string& name) const { return typed<float>(*this, DType::F32, name); }
std::vector<double> Tensor::as_f64(const std::string& name) const { return typed<double>(*this, DType::F64, name); }

template <typename T>
static Tensor make(DType d, std::vector<int64_t> shape, const std::vector<T>& v) {
  Tensor t;
  t.dtype = d;
  t.shape = std::move(shape);
  if (t.numel() != static_cast<int64_t>(v.size())) fail("safetensors: shape does not match {} values", v.size());
  t.data.resize(v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(t.data.data(), v.data(), t.data.size());
  return t;
}
Tensor Tensor::from_f32(std::vector<int64_t> s, const std::vector<float>& v) { return make(DType::F32, std::move(s), v); }
Tensor Tensor::from_f64(std::vector<int64_t> s, const std::vector<double>& v) { return make(DType::F64, std::move(s), v); }
Tensor Tensor::from_i32(std::vector<int64_t> s, const std::vector<int32_t>& v) { return make(DType::I32, std::move(s), v); }
Tensor Tensor::from_i16(std::vector<int64_t> s, const std::vector<int16_t>& v) { return make(DType::I16, std::move(s), v); }

const Tensor& File::at(const std::string& name, const std::string& path) const {
  auto it = tensors.find(name);
  if (it == tensors.end()) fail("{}: missing tensor '{}'", path, name);
  return it->second;
}

File parse(const std::string& bytes, const std::string& path) {
  if (bytes.size() < 8) fail("{}: offset 0: file is {} bytes, shorter than the 8-byte header length", path, bytes.size());
  uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | static_cast<uint8_t>(bytes[static_cast<size_t>(i)]);
  if (n < 2 || n > kMaxHeader) fail("{}: offset 0: header length {} out of bounds [2, {}]", path, n, kMaxHeader);
  if (n > bytes.size() - 8) fail("{}: offset 0: header length {} runs past the end of the file ({} bytes)", path, n, bytes.size());
  const std::string text = bytes.substr(8, n);
  if (text[0] != '{') fail("{}: offset 8: header must begin with '{{'", path);
  const nlohmann::json j = parse_header_json(text, path);
  if (!j.is_object()) fail("{}: offset 8: header is not a JSON object", path);

  File f;
  const uint64_t data_len = bytes.size() - 8 - n;
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    const std::string where = fmt::format("{}: tensor '{}'", path, key);
    if (key == "__metadata__") {
      if (!it->is_object()) fail("{}: __metadata__ must be an object of strings", path);
      for (auto m = it->begin(); m != it->end(); ++m) {
        if (!m->is_string()) fail("{}: __metadata__.{} must be a string", path, m.key());
        f.metadata[m.key()] = m->get<std::string>();
      }
      continue;
    }
    const auto& e = *it;
    if (!e.is_object() || !e.contains("dtype") || !e.contains("shape") || !e.contains("data_offsets") ||
        !e["dtype"].is_string() || !e["shape"].is_array() || !e["data_offsets"].is_array() || e["data_offsets"].size() != 2)
      fail("{}: expected {{dtype, shape, data_offsets[2]}}", where);
    Tensor t;
    t.dtype = dtype_from(e["dtype"].get<std::string>(), where);
    uint64_t numel = 1;
    for (const auto& s : e["shape"]) {
      if (!s.is_number_unsigned()) fail("{}: shape entries must be non-negative integers", where);
      const uint64_t d = s.get<uint64_t>();
      if (d != 0 && numel > std::numeric_limits<uint64_t>::max() / d) fail("{}: shape product overflows", where);
      numel *= d;
      t.shape.push_back(static_cast<int64_t>(d));
    }
    const uint64_t esz = dtype_size(t.dtype);
    if (numel > std::numeric_limits<uint64_t>::max() / esz) fail("{}: shape x dtype size overflows", where);
    const auto& o = e["data_offsets"];
    if (!o[0].is_number_unsigned() || !o[1].is_number_unsigned()) fail("{}: data_offsets must be non-negative integers", where);
    const uint64_t b = o[0].get<uint64_t>(), en = o[1].get<uint64_t>();
    if (b > en || en > data_len) fail("{}: data_offsets [{}, {}] outside the {} data bytes", where, b, en, data_len);
    if (en - b != numel * esz) fail("{}: data_offsets span {} bytes, shape and dtype need {}", where, en - b, numel * esz);
    ranges.emplace_back(b, en);
    const size_t base = 8 + n;
    t.data.assign(bytes.begin() + static_cast<std::ptrdiff_t>(base + b), bytes.begin() + static_cast<std::ptrdiff_t>(base + en));
    f.tensors.emplace(key, std::move(t));
  }
  std::sort(ranges.begin(), ranges.end());
  uint64_t pos = 0;
  for (const auto& [b, e] : ranges) {
    if (b != pos) fail("{}: tensor data {} at byte {} of the data (expected {}, no gaps or overlaps)", path, b < pos ? "overlaps" : "leaves a gap", b, pos);
    pos = e;
  }
  if (pos != data_len) fail("{}: tensors cover {} of {} data bytes", path, pos, data_len);
  return f;
}

File read(const std::string& path) { return parse(read_file(path), path); }

std::string serialize(const File& f) {
  nlohmann::ordered_json j;
  if (!f.metadata.empty()) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const auto& [k, v] : f.metadata) m[k] = v;
    j["__metadata__"] = m;
  }
  uint64_t off = 0;
  for (const auto& [name, t] : f.tensors) {
    j[name] = {{"dtype", dtype_name(t.dtype)}, {"shape", t.shape}, {"data_offsets", {off, off + t.data.size()}}};
    off += t.data.size();
  }
  std::string h = j.dump();
  while ((8 + h.size()) % 8 != 0) h.push_back(' ');  // align data to 8 bytes, as the reference writer does
  std::string out(8, '\0');
  uint64_t n = h.size();
  for (int i = 0; i < 8; ++i) out[static_cast<size_t>(i)] = static_cast<char>((n >> (8 * i)) & 0xff);
  out += h;
  for (const auto& kv : f.tensors) out.append(reinterpret_cast<const char*>(kv.second.data.data()), kv.second.data.size());
  return out;
}

void write(const std::string& path, const File& f) { write_file_atomic(path, serialize(f)); }

}  // namespace spikenerf::safetensors
