// ONNX frontend: arbitrary bytes → protobuf parse → graph_from_onnx, with external data allowed
// only from a scratch model folder that holds one data file. The frontend must never open a
// file outside that folder: every path it accepts is checked here to resolve inside it.
//
// SPIKENERF_WRITE_SEEDS=DIR fuzz_onnx writes the seeds: a torch.onnx.export-style NeRF MLP
// (Gemm or MatMul+Add, Split or Slice), the same with one initializer as external data, and
// one with an external path that climbs out of the folder.
#include "compiler/frontends/onnx.hpp"
#include "tests/fuzz/fuzz_common.hpp"
#include "workloads/io/atomic_file.hpp"

#include <onnx/onnx_pb.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace {

namespace fs = std::filesystem;
using spikenerf::nerf::PEConfig;

const PEConfig kPe{1, 1, true};  // 9 + 9 inputs

const std::string& scratch() {
  static const std::string dir = [] {
    const auto d = fs::temp_directory_path() / ("spikenerf_fuzz_onnx_" + std::to_string(::getpid()));
    fs::create_directories(d);
    spikenerf::write_file_atomic((d / "w.bin").string(), std::string(4096, '\x01'));
    return d.string();
  }();
  return dir;
}

// A small nerf-pytorch MLP (width 4, d1 = d2 = 1, view 2) in the layout the frontend expects.
struct Builder {
  onnx::ModelProto m;
  onnx::GraphProto* g;
  int k = 0;
  bool matmul = false, slice = false;
  Builder() {
    m.set_ir_version(8);
    m.add_opset_import()->set_version(13);
    g = m.mutable_graph();
    g->set_name("nerf");
  }
  std::string init(const std::string& name, std::vector<int64_t> dims) {
    int64_t n = 1;
    for (auto d : dims) n *= d;
    std::vector<float> v(static_cast<size_t>(n));
    for (size_t i = 0; i < v.size(); ++i) v[i] = 0.1f * static_cast<float>((i * 7) % 11) - 0.5f;
    auto* t = g->add_initializer();
    t->set_name(name);
    t->set_data_type(onnx::TensorProto::FLOAT);
    for (auto d : dims) t->add_dims(d);
    t->set_raw_data(std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4));
    return name;
  }
  std::string scalar(const std::string& name, float x) {
    auto* t = g->add_initializer();
    t->set_name(name);
    t->set_data_type(onnx::TensorProto::FLOAT);
    t->set_raw_data(std::string(reinterpret_cast<const char*>(&x), 4));
    return name;
  }
  std::string i64(const std::string& name, const std::vector<int64_t>& v) {
    auto* t = g->add_initializer();
    t->set_name(name);
    t->set_data_type(onnx::TensorProto::INT64);
    t->add_dims(static_cast<int64_t>(v.size()));
    for (auto x : v) t->add_int64_data(x);
    return name;
  }
  onnx::NodeProto* node(const std::string& op, std::vector<std::string> in, std::vector<std::string> out) {
    auto* n = g->add_node();
    n->set_op_type(op);
    n->set_name("/" + op + std::to_string(k));
    for (auto& i : in) n->add_input(i);
    for (auto& o : out) n->add_output(o);
    return n;
  }
  static void attr(onnx::NodeProto* n, const char* a, int64_t v) {
    auto* x = n->add_attribute();
    x->set_name(a);
    x->set_type(onnx::AttributeProto::INT);
    x->set_i(v);
  }
  std::string tmp() { return "t" + std::to_string(k++); }
  std::string linear(const std::string& nm, int out, int in, const std::string& x) {
    const std::string y = tmp();
    if (!matmul) {
      attr(node("Gemm", {x, init(nm + ".weight", {out, in}), init(nm + ".bias", {out})}, {y}), "transB", 1);
    } else {
      const std::string mm = tmp();
      node("MatMul", {x, init(nm + ".weight_t", {in, out})}, {mm});
      node("Add", {mm, init(nm + ".bias", {out})}, {y});
    }
    return y;
  }
  std::string act(const std::string& nm, const std::string& x) {
    const std::string r = tmp(), c = tmp();
    node("Relu", {x}, {r});
    node("Clip", {r, scalar(nm + ".lo", 0.f), scalar(nm + ".alpha", 2.f)}, {c});
    return c;
  }
  onnx::ModelProto build() {
    const int nx = kPe.n_x(), nd = kPe.n_d(), W = 4, V = 2;
    auto* in = g->add_input();
    in->set_name("x");
    auto* sh = in->mutable_type()->mutable_tensor_type();
    sh->set_elem_type(onnx::TensorProto::FLOAT);
    sh->mutable_shape()->add_dim()->set_dim_param("N");
    sh->mutable_shape()->add_dim()->set_dim_value(nx + nd);
    if (!slice) {
      attr(node("Split", {"x", i64("split_sizes", {nx, nd})}, {"pts", "views"}), "axis", -1);
    } else {
      node("Slice", {"x", i64("s0", {0}), i64("e0", {nx}), i64("a0", {-1})}, {"pts"});
      node("Slice", {"x", i64("s1", {nx}), i64("e1", {INT64_MAX}), i64("a1", {-1})}, {"views"});
    }
    std::string h = act("pts_linears.0", linear("pts_linears.0", W, nx, "pts"));
    const std::string c = tmp();
    attr(node("Concat", {"pts", h}, {c}), "axis", -1);
    h = act("pts_linears.1", linear("pts_linears.1", W, nx + W, c));
    const std::string alpha = linear("alpha_linear", 1, W, h);
    const std::string f = linear("feature_linear", W, W, h);
    const std::string hv = tmp();
    attr(node("Concat", {f, "views"}, {hv}), "axis", -1);
    const std::string v = act("views_linears.0", linear("views_linears.0", V, W + nd, hv));
    const std::string rgb = linear("rgb_linear", 3, V, v), srgb = tmp();
    node("Sigmoid", {rgb}, {srgb});
    attr(node("Concat", {srgb, alpha}, {"out"}), "axis", -1);
    g->add_output()->set_name("out");
    return m;
  }
};

void to_external(onnx::ModelProto& m, const std::string& location) {
  auto* t = m.mutable_graph()->mutable_initializer(0);
  const size_t n = t->raw_data().size();
  t->clear_raw_data();
  t->set_data_location(onnx::TensorProto::EXTERNAL);
  for (const auto& [k, v] : std::vector<std::pair<std::string, std::string>>{
           {"location", location}, {"offset", "0"}, {"length", std::to_string(n)}}) {
    auto* e = t->add_external_data();
    e->set_key(k);
    e->set_value(v);
  }
}

void write_seeds(const std::string& dir) {
  int i = 0;
  for (bool mm : {false, true})
    for (bool sl : {false, true}) {
      Builder b;
      b.matmul = mm;
      b.slice = sl;
      spikenerf::write_file_atomic(dir + "/mlp_" + std::to_string(i++) + ".onnx", b.build().SerializeAsString());
    }
  for (const char* loc : {"w.bin", "../w.bin", "sub/../../../etc/passwd"}) {
    Builder b;
    onnx::ModelProto m = b.build();
    to_external(m, loc);
    spikenerf::write_file_atomic(dir + "/external_" + std::to_string(i++) + ".onnx", m.SerializeAsString());
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("SPIKENERF_WRITE_SEEDS")) {
    write_seeds(dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  onnx::ModelProto m;
  if (!m.ParseFromArray(data, static_cast<int>(size))) return 0;  // load_onnx rejects these as Error
  // Every external-data location the frontend could open must stay inside the folder.
  const fs::path base = fs::weakly_canonical(scratch());
  spikenerf::fuzz::only_spikenerf_errors("onnx", [&] {
    const auto g = spikenerf::frontends::graph_from_onnx(m, kPe, "fuzz.onnx", scratch());
    for (const auto& t : m.graph().initializer())
      for (const auto& kv : t.external_data())
        if (kv.key() == "location" && t.data_location() == onnx::TensorProto::EXTERNAL) {
          const fs::path p = fs::weakly_canonical(base / kv.value());
          const auto mm = std::mismatch(base.begin(), base.end(), p.begin(), p.end());
          SPIKENERF_FUZZ_CHECK(mm.first == base.end());
        }
    (void)g;
  });
  return 0;
}
