#include "compiler/frontends/onnx.hpp"

#include "compiler/frontends/native.hpp"
#include "workloads/io/atomic_file.hpp"
#include "workloads/io/error.hpp"

#include <onnx/onnx_pb.h>

#include <algorithm>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace spikenerf::frontends {

using ir::GNode;
using ir::OpKind;

namespace {

const char* kSupported = "Gemm, MatMul, Add, Relu, Clip, Concat, Split, Slice, Sigmoid, Constant, Identity";

struct Tensor {
  std::vector<int64_t> dims;
  std::vector<double> v;  // float, double or integer data as double
  int64_t rows() const { return dims.size() == 2 ? dims[0] : 1; }
  int64_t cols() const { return dims.empty() ? 1 : dims.back(); }
};

// A value of the graph: a node of the IR (with a pending Sigmoid/Relu marker for the heads)
// or a constant tensor.
struct Value {
  int node = -1;
  bool sigmoid = false, relu_out = false;
  const Tensor* constant = nullptr;
};

class Importer {
 public:
  Importer(const onnx::ModelProto& m, const nerf::PEConfig& pe, std::string name, std::string dir)
      : m_(m), pe_(pe), name_(std::move(name)), dir_(std::move(dir)) {}

  ir::Graph run() {
    const auto& gp = m_.graph();
    g_.name = name_;
    int gx = -1, gd = -1;
    add_input_groups(g_, pe_, gx, gd);
    for (const auto& t : gp.initializer()) tensors_[t.name()] = tensor(t, "initializer '" + t.name() + "'");
    // The one non-initializer input is [γ(x), γ(d)].
    std::vector<std::string> ins;
    for (const auto& i : gp.input())
      if (!tensors_.count(i.name())) ins.push_back(i.name());
    if (ins.size() != 1) fail("{}: {} graph inputs (expected one [N, {}] input)", name_, ins.size(), g_.n_inputs);
    {
      GNode c;
      c.kind = OpKind::CONCAT;
      c.name = ins[0];
      c.in = {gx, gd};
      c.width = g_.n_inputs;
      values_[ins[0]].node = g_.add(std::move(c));
    }
    for (int k = 0; k < gp.node_size(); ++k) import(gp.node(k), k);
    heads();
    ir::verify(g_, name_);
    return g_;
  }

 private:
  const onnx::ModelProto& m_;
  nerf::PEConfig pe_;
  std::string name_, dir_;
  ir::Graph g_;
  std::map<std::string, Tensor> tensors_;
  std::map<std::string, Value> values_;
  std::map<std::string, Tensor> consts_;  // Constant node outputs

  std::string where(const onnx::NodeProto& n, int k) const {
    return fmt::format("{}: node {} '{}' ({})", name_, k, n.name(), n.op_type());
  }

  // A non-negative decimal integer (external data offset/length); fuzz_onnx found std::stoll's
  // own exception escaping here.
  static int64_t parse_count(const std::string& v, const std::string& at, const char* key) {
    int64_t x = 0;
    const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
    if (v.empty() || ec != std::errc() || end != v.data() + v.size() || x < 0)
      fail("{}: external data {} '{}' is not a non-negative integer", at, key, v);
    return x;
  }

  std::vector<char> external_bytes(const onnx::TensorProto& t, const std::string& at) const {
    std::string loc;
    int64_t offset = 0, length = -1;
    for (const auto& kv : t.external_data()) {
      if (kv.key() == "location") loc = kv.value();
      else if (kv.key() == "offset") offset = parse_count(kv.value(), at, "offset");
      else if (kv.key() == "length") length = parse_count(kv.value(), at, "length");
    }
    if (dir_.empty()) fail("{}: external data is not allowed here", at);
    namespace fs = std::filesystem;
    const fs::path rel(loc);
    if (loc.empty() || rel.is_absolute()) fail("{}: external data location '{}' must be a relative path", at, loc);
    fs::path base, p;
    try {
      base = fs::weakly_canonical(fs::path(dir_));
      p = fs::weakly_canonical(base / rel);
    } catch (const fs::filesystem_error& e) {
      fail("{}: external data location '{}': {}", at, loc, e.what());
    }
    const auto mm = std::mismatch(base.begin(), base.end(), p.begin(), p.end());
    if (mm.first != base.end()) fail("{}: external data '{}' is outside the model folder {}", at, loc, base.string());
    std::ifstream f(p, std::ios::binary);
    if (!f) fail("{}: cannot open external data {}", at, p.string());
    f.seekg(0, std::ios::end);
    const int64_t size = f.tellg();
    if (offset < 0 || offset > size) fail("{}: external data offset {} outside {} ({} B)", at, offset, p.string(), size);
    if (length < 0) length = size - offset;
    if (length > size - offset)
      fail("{}: external data of {} B at offset {} outside {} ({} B)", at, length, offset, p.string(), size);
    std::vector<char> b(static_cast<size_t>(length));
    f.seekg(offset);
    f.read(b.data(), length);
    return b;
  }

  Tensor tensor(const onnx::TensorProto& t, const std::string& at) const {
    Tensor r;
    int64_t count = 1;
    for (auto d : t.dims()) {
      if (d < 0 || d > (int64_t{1} << 31)) fail("{}: dimension {}", at, d);
      r.dims.push_back(d);
      count *= d;
      if (count > (int64_t{1} << 31)) fail("{}: too many elements", at);
    }
    std::string raw;
    const bool external = t.data_location() == onnx::TensorProto::EXTERNAL;
    if (external) {
      const auto b = external_bytes(t, at);
      raw.assign(b.begin(), b.end());
    } else {
      raw = t.raw_data();
    }
    const bool has_raw = external || !raw.empty();
    auto from_raw = [&](size_t esz, auto conv) {
      if (raw.size() != static_cast<size_t>(count) * esz)
        fail("{}: {} raw bytes for {} elements of {} B", at, raw.size(), count, esz);
      for (int64_t i = 0; i < count; ++i) r.v.push_back(conv(raw.data() + i * static_cast<int64_t>(esz)));
    };
    switch (t.data_type()) {
      case onnx::TensorProto::FLOAT:
        if (has_raw) from_raw(4, [](const char* p) { float f; std::memcpy(&f, p, 4); return static_cast<double>(f); });
        else for (float f : t.float_data()) r.v.push_back(f);
        break;
      case onnx::TensorProto::DOUBLE:
        if (has_raw) from_raw(8, [](const char* p) { double d; std::memcpy(&d, p, 8); return d; });
        else for (double d : t.double_data()) r.v.push_back(d);
        break;
      case onnx::TensorProto::INT64:
        if (has_raw) from_raw(8, [](const char* p) { int64_t d; std::memcpy(&d, p, 8); return static_cast<double>(d); });
        else for (auto d : t.int64_data()) r.v.push_back(static_cast<double>(d));
        break;
      case onnx::TensorProto::INT32:
        if (has_raw) from_raw(4, [](const char* p) { int32_t d; std::memcpy(&d, p, 4); return static_cast<double>(d); });
        else for (auto d : t.int32_data()) r.v.push_back(d);
        break;
      default: fail("{}: tensor data type {} (expected float, double, int32 or int64)", at, t.data_type());
    }
    if (static_cast<int64_t>(r.v.size()) != count) fail("{}: {} values for shape of {} elements", at, r.v.size(), count);
    for (double x : r.v)
      if (!std::isfinite(x)) fail("{}: non-finite value", at);
    return r;
  }

  const Tensor* constant(const std::string& s) const {
    if (auto it = tensors_.find(s); it != tensors_.end()) return &it->second;
    if (auto it = consts_.find(s); it != consts_.end()) return &it->second;
    return nullptr;
  }
  int node_of(const onnx::NodeProto& n, int k, int i) {
    if (i >= n.input_size()) fail("{}: missing input {}", where(n, k), i);
    auto it = values_.find(n.input(i));
    if (it == values_.end() || it->second.node < 0)
      fail("{}: input '{}' is not a computed value (undefined, or a constant where data is expected)", where(n, k),
           n.input(i));
    if (it->second.sigmoid || it->second.relu_out)
      fail("{}: input '{}' is a Sigmoid/Relu output head; only the graph output may use it", where(n, k), n.input(i));
    return it->second.node;
  }
  const Tensor& const_of(const onnx::NodeProto& n, int k, int i) {
    if (i >= n.input_size()) fail("{}: missing input {}", where(n, k), i);
    const Tensor* t = constant(n.input(i));
    if (!t) fail("{}: input '{}' must be a constant (initializer or Constant)", where(n, k), n.input(i));
    return *t;
  }
  int width(int node) const { return g_.nodes[static_cast<size_t>(node)].width; }
  const onnx::AttributeProto* attr(const onnx::NodeProto& n, const char* a) const {
    for (const auto& x : n.attribute())
      if (x.name() == a) return &x;
    return nullptr;
  }
  // An index or size given as a constant (stored as double): finite (checked at read), clamped
  // to ±2^62 before the conversion, since ONNX writes INT64_MAX for "to the end" and a double
  // that large does not convert to int64 (fuzz_onnx found that cast).
  static int64_t as_index(double v) { return static_cast<int64_t>(std::clamp(v, -4.6e18, 4.6e18)); }
  double scalar_input(const onnx::NodeProto& n, int k, int i) {
    const auto& t = const_of(n, k, i);
    if (t.v.empty()) fail("{}: input {} '{}' is an empty tensor (expected a scalar)", where(n, k), i, n.input(i));
    return t.v[0];
  }
  int64_t index_input(const onnx::NodeProto& n, int k, int i) { return as_index(scalar_input(n, k, i)); }
  int64_t index_attr(const onnx::NodeProto& n, int k, const char* a) const {
    const auto* x = attr(n, a);
    if (!x || x->ints_size() < 1) fail("{}: attribute '{}' missing or empty", where(n, k), a);
    return x->ints(0);
  }
  void last_axis(const onnx::NodeProto& n, int k, int64_t axis) const {
    if (axis != -1 && axis != 1) fail("{}: axis {} (only the feature axis, 1 or -1, is supported)", where(n, k), axis);
  }
  void out(const onnx::NodeProto& n, int i, Value v) {
    if (i < n.output_size()) values_[n.output(i)] = v;
  }
  int linear(const std::string& nm, int in, Eigen::MatrixXd W, Eigen::VectorXd b) {
    GNode l;
    l.kind = OpKind::LINEAR;
    l.name = nm;
    l.in = {in};
    l.width = static_cast<int>(W.rows());
    l.W = std::move(W);
    l.b = std::move(b);
    return g_.add(std::move(l));
  }
  int slice(const std::string& nm, int in, int begin, int w) {
    GNode s;
    s.kind = OpKind::SLICE;
    s.name = nm;
    s.in = {in};
    s.slice_begin = begin;
    s.width = w;
    return g_.add(std::move(s));
  }

  void import(const onnx::NodeProto& n, int k) {
    const std::string& op = n.op_type();
    const std::string at = where(n, k);
    if (!n.domain().empty() && n.domain() != "ai.onnx")
      fail("{}: unsupported op {} of domain '{}' (supported: {})", at, op, n.domain(), kSupported);
    // Every op below reads output 0, and every op but Constant reads input 0 (fuzz_onnx found a
    // Relu without inputs reading past the end of the protobuf's input list).
    if (n.output_size() < 1) fail("{}: the node has no output", at);
    if (op != "Constant" && n.input_size() < 1) fail("{}: the node has no input", at);
    if (op == "Constant") {
      const auto* v = attr(n, "value");
      if (!v || !v->has_t()) fail("{}: Constant without a tensor 'value'", at);
      consts_[n.output(0)] = tensor(v->t(), at);
    } else if (op == "Identity") {
      if (const Tensor* t = constant(n.input(0))) consts_[n.output(0)] = *t;
      else out(n, 0, Value{node_of(n, k, 0)});
    } else if (op == "Gemm") {
      const int x = node_of(n, k, 0);
      const Tensor& B = const_of(n, k, 1);
      for (const char* a : {"transA"})
        if (const auto* p = attr(n, a); p && p->i() != 0) fail("{}: {} = {} (expected 0)", at, a, p->i());
      const bool transB = attr(n, "transB") && attr(n, "transB")->i() != 0;
      const double alpha = attr(n, "alpha") ? attr(n, "alpha")->f() : 1.0;
      const double beta = attr(n, "beta") ? attr(n, "beta")->f() : 1.0;
      if (B.dims.size() != 2) fail("{}: B has {} dimensions (expected 2)", at, B.dims.size());
      const int64_t out_w = transB ? B.dims[0] : B.dims[1], in_w = transB ? B.dims[1] : B.dims[0];
      if (in_w != width(x)) fail("{}: B is {}x{} but the input has width {}", at, B.dims[0], B.dims[1], width(x));
      Eigen::MatrixXd W(out_w, in_w);
      for (int64_t o = 0; o < out_w; ++o)
        for (int64_t i = 0; i < in_w; ++i) W(o, i) = alpha * (transB ? B.v[o * in_w + i] : B.v[i * out_w + o]);
      Eigen::VectorXd b = Eigen::VectorXd::Zero(out_w);
      if (n.input_size() > 2 && !n.input(2).empty()) {
        const Tensor& C = const_of(n, k, 2);
        if (static_cast<int64_t>(C.v.size()) != out_w) fail("{}: C has {} values (expected {})", at, C.v.size(), out_w);
        for (int64_t o = 0; o < out_w; ++o) b(o) = beta * C.v[static_cast<size_t>(o)];
      }
      out(n, 0, {linear(n.name(), x, std::move(W), std::move(b))});
    } else if (op == "MatMul") {
      const int x = node_of(n, k, 0);
      const Tensor& B = const_of(n, k, 1);  // in × out (x · B)
      if (B.dims.size() != 2 || B.dims[0] != width(x))
        fail("{}: B must be {} x out, got {} dimensions", at, width(x), B.dims.size());
      Eigen::MatrixXd W(B.dims[1], B.dims[0]);
      for (int64_t o = 0; o < B.dims[1]; ++o)
        for (int64_t i = 0; i < B.dims[0]; ++i) W(o, i) = B.v[static_cast<size_t>(i * B.dims[1] + o)];
      out(n, 0, {linear(n.name(), x, std::move(W), Eigen::VectorXd::Zero(B.dims[1]))});
    } else if (op == "Add") {
      // Only MatMul + Add: the bias joins the linear node (its output must have no other user).
      int xi = 0;
      if (!values_.count(n.input(0)) && n.input_size() > 1) xi = 1;
      const int x = node_of(n, k, xi);
      const Tensor& b = const_of(n, k, 1 - xi);
      GNode& l = g_.nodes[static_cast<size_t>(x)];
      if (l.kind != OpKind::LINEAR || uses(n.input(xi)) != 1)
        fail("{}: Add is supported only as the bias of a MatMul used nowhere else", at);
      if (static_cast<int64_t>(b.v.size()) != l.width) fail("{}: bias has {} values (expected {})", at, b.v.size(), l.width);
      for (int o = 0; o < l.width; ++o) l.b(o) += b.v[static_cast<size_t>(o)];
      out(n, 0, {x});
    } else if (op == "Relu") {
      const auto& v = values_.find(n.input(0));
      if (v == values_.end() || v->second.node < 0) fail("{}: input '{}' is not a computed value", at, n.input(0));
      GNode r;
      r.kind = OpKind::RELU;
      r.name = n.name();
      r.in = {v->second.node};
      r.width = width(v->second.node);
      const int id = g_.add(std::move(r));
      // A Relu whose operand is a linear of width 1 may be σ's host ReLU: remember the pre-activation too.
      Value val{id};
      pre_relu_[n.output(0)] = v->second.node;
      out(n, 0, val);
    } else if (op == "Clip") {
      const int x = node_of(n, k, 0);
      double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
      if (const auto* a = attr(n, "min")) lo = a->f();
      if (const auto* a = attr(n, "max")) hi = a->f();
      if (n.input_size() > 1 && !n.input(1).empty()) lo = scalar_input(n, k, 1);
      if (n.input_size() > 2 && !n.input(2).empty()) hi = scalar_input(n, k, 2);
      GNode c;
      c.kind = OpKind::CLIP;
      c.name = n.name();
      c.in = {x};
      c.width = width(x);
      c.lo = lo;
      c.hi = hi;
      out(n, 0, {g_.add(std::move(c))});
    } else if (op == "Concat") {
      const auto* a = attr(n, "axis");
      last_axis(n, k, a ? a->i() : 0);
      GNode c;
      c.kind = OpKind::CONCAT;
      c.name = n.name();
      for (int i = 0; i < n.input_size(); ++i) {
        const auto v = values_.find(n.input(i));
        if (v != values_.end() && (v->second.sigmoid || v->second.relu_out) && n.output(0) != output_name()) {
          fail("{}: a Sigmoid output feeds a Concat that is not the graph output", at);
        }
        if (v != values_.end() && (v->second.sigmoid || v->second.relu_out)) {
          concat_heads_.push_back(v->second);
          c.in.push_back(v->second.node);
        } else {
          c.in.push_back(node_of(n, k, i));
        }
        c.width += width(c.in.back());
      }
      out(n, 0, {g_.add(std::move(c))});
    } else if (op == "Split") {
      const int x = node_of(n, k, 0);
      const auto* a = attr(n, "axis");
      last_axis(n, k, a ? a->i() : 0);
      std::vector<int64_t> sizes;
      if (const auto* s = attr(n, "split")) sizes.assign(s->ints().begin(), s->ints().end());
      else if (n.input_size() > 1 && !n.input(1).empty())
        for (double v : const_of(n, k, 1).v) sizes.push_back(as_index(v));
      else
        for (int i = 0; i < n.output_size(); ++i) sizes.push_back(width(x) / n.output_size());
      if (static_cast<int>(sizes.size()) != n.output_size())
        fail("{}: {} split sizes for {} outputs", at, sizes.size(), n.output_size());
      int64_t b = 0;
      for (int i = 0; i < n.output_size(); ++i) {
        if (sizes[static_cast<size_t>(i)] <= 0 || sizes[static_cast<size_t>(i)] > width(x) - b)
          fail("{}: split sizes exceed the input width {}", at, width(x));
        out(n, i, {slice(n.output(i), x, static_cast<int>(b), static_cast<int>(sizes[static_cast<size_t>(i)]))});
        b += sizes[static_cast<size_t>(i)];
      }
    } else if (op == "Slice") {
      const int x = node_of(n, k, 0);
      const int64_t w = width(x);
      int64_t start = 0, end = w, axis = -1, step = 1;
      if (attr(n, "starts")) {  // opset < 10
        start = index_attr(n, k, "starts");
        end = index_attr(n, k, "ends");
        if (attr(n, "axes")) axis = index_attr(n, k, "axes");
      } else {
        start = index_input(n, k, 1);
        end = index_input(n, k, 2);
        if (n.input_size() > 3 && !n.input(3).empty()) axis = index_input(n, k, 3);
        if (n.input_size() > 4 && !n.input(4).empty()) step = index_input(n, k, 4);
      }
      last_axis(n, k, axis);
      if (step != 1) fail("{}: step {} (only 1 is supported)", at, step);
      if (start < 0) start += w;
      if (end < 0) end += w;
      start = std::clamp<int64_t>(start, 0, w);
      end = std::clamp<int64_t>(end, 0, w);
      if (end <= start) fail("{}: empty slice [{}, {})", at, start, end);
      out(n, 0, {slice(n.name(), x, static_cast<int>(start), static_cast<int>(end - start))});
    } else if (op == "Sigmoid") {
      Value v{node_of(n, k, 0)};
      v.sigmoid = true;
      out(n, 0, v);
    } else {
      fail("{}: unsupported op {} (supported: {})", at, op, kSupported);
    }
    // A Relu directly on a width-1 linear may be the host ReLU of σ: resolved in heads().
  }

  int uses(const std::string& value) const {
    int c = 0;
    for (const auto& n : m_.graph().node())
      for (const auto& i : n.input()) c += i == value;
    for (const auto& o : m_.graph().output()) c += o.name() == value;
    return c;
  }
  std::string output_name() const { return m_.graph().output_size() == 1 ? m_.graph().output(0).name() : ""; }

  std::map<std::string, int> pre_relu_;
  std::vector<Value> concat_heads_;

  void head(const char* which, const char* act, int node) {
    GNode h;
    h.kind = OpKind::HEAD;
    h.name = which;
    h.head = which;
    h.activation = act;
    h.in = {node};
    h.width = width(node);
    g_.add(std::move(h));
  }
  // σ's pre-activation: strip a host Relu (σ is ReLU'd by the compositor).
  int sigma_pre(int node) const {
    const GNode& x = g_.nodes[static_cast<size_t>(node)];
    if (x.kind == OpKind::RELU && g_.nodes[static_cast<size_t>(x.in[0])].kind == OpKind::LINEAR) return x.in[0];
    return node;
  }

  void heads() {
    const auto& gp = m_.graph();
    std::vector<int> outs;
    for (const auto& o : gp.output()) {
      auto it = values_.find(o.name());
      if (it == values_.end() || it->second.node < 0) fail("{}: graph output '{}' is not computed", name_, o.name());
      outs.push_back(it->second.node);
    }
    int sigma = -1, rgb = -1;
    auto take = [&](int node) {
      const int w = width(node);
      if (w == 1 && sigma < 0) sigma = sigma_pre(node);
      else if (w == 3 && rgb < 0) rgb = node;
      else fail("{}: output part of width {} (expected σ of width 1 and rgb of width 3)", name_, w);
    };
    if (outs.size() == 1) {
      const GNode& c = g_.nodes[static_cast<size_t>(outs[0])];
      if (c.kind != OpKind::CONCAT || c.in.size() != 2 || c.width != 4)
        fail("{}: the single output must be Concat(rgb, σ) of width 4", name_);
      for (int x : c.in) take(x);
    } else if (outs.size() == 2) {
      for (int x : outs) take(x);
    } else {
      fail("{}: {} graph outputs (expected 1 or 2)", name_, outs.size());
    }
    head("sigma", "relu", sigma);
    head("rgb", "sigmoid", rgb);
    passes_remove_dead();
  }
  void passes_remove_dead();
};

}  // namespace

}  // namespace spikenerf::frontends

#include "compiler/passes/fold_linear.hpp"

namespace spikenerf::frontends {
namespace {
void Importer::passes_remove_dead() { passes::remove_dead(g_); }
}  // namespace

ir::Graph graph_from_onnx(const onnx::ModelProto& m, const nerf::PEConfig& pe, const std::string& name,
                          const std::string& model_dir) {
  return Importer(m, pe, name, model_dir).run();
}

ir::Graph load_onnx(const std::string& path, const nerf::PEConfig& pe) {
  const std::string bytes = read_file(path);
  onnx::ModelProto m;
  if (!m.ParseFromString(bytes)) fail("{}: not a valid ONNX model (protobuf parse failed)", path);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return graph_from_onnx(m, pe, path, dir.empty() ? "." : dir);
}

}  // namespace spikenerf::frontends
