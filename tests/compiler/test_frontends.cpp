// Graph IR, fold_linear, and the native and ONNX frontends: the same network through either
// frontend gives a byte-identical program; ONNX graphs are built with the ONNX C++ API.
#include "compiler/frontends/lower.hpp"
#include "compiler/frontends/native.hpp"
#include "compiler/frontends/onnx.hpp"
#include "compiler/isa/program_io.hpp"
#include "compiler/passes/calibrate.hpp"
#include "compiler/passes/fold_linear.hpp"
#include "compiler/passes/pipeline.hpp"
#include "snn_fixtures.hpp"
#include "workloads/io/atomic_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <onnx/onnx_pb.h>

#include <filesystem>
#include <random>
#include <tuple>

namespace spikenerf {
namespace {

using ::testing::HasSubstr;
using test::error_of;

struct Net {
  nerf::PEConfig pe;
  nerf::Network net;
};

Net small_net(bool relu_feature = false) {
  Net n;
  n.pe.lx = 2;
  n.pe.ld = 1;
  nerf::MlpConfig cfg;
  cfg.width = 16;
  cfg.d1 = 2;
  cfg.d2 = 2;
  cfg.view_width = 8;
  cfg.relu_feature = relu_feature;
  n.net = nerf::make_network(cfg, n.pe, 3.f, 7);
  std::mt19937 g(3);
  for (auto& a : n.net.alpha) a = std::uniform_real_distribution<float>(0.5f, 2.f)(g);
  return n;
}

// ---- a torch.onnx.export-style model built with the ONNX C++ API ----------------------------
struct OnnxBuilder {
  onnx::ModelProto m;
  onnx::GraphProto* g;
  int k = 0;
  bool matmul = false;  // MatMul+Add instead of Gemm
  bool slice = false;   // Slice instead of Split
  OnnxBuilder() {
    m.set_ir_version(8);
    m.add_opset_import()->set_version(13);
    g = m.mutable_graph();
    g->set_name("nerf");
  }
  std::string init(const std::string& name, std::vector<int64_t> dims, const std::vector<float>& v) {
    auto* t = g->add_initializer();
    t->set_name(name);
    t->set_data_type(onnx::TensorProto::FLOAT);
    for (auto d : dims) t->add_dims(d);
    t->set_raw_data(std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4));
    return name;
  }
  std::string init_i64(const std::string& name, const std::vector<int64_t>& v) {
    auto* t = g->add_initializer();
    t->set_name(name);
    t->set_data_type(onnx::TensorProto::INT64);
    t->add_dims(static_cast<int64_t>(v.size()));
    for (auto x : v) t->add_int64_data(x);
    return name;
  }
  onnx::NodeProto* node(const std::string& op, std::vector<std::string> in, std::vector<std::string> out,
                        const std::string& name) {
    auto* n = g->add_node();
    n->set_op_type(op);
    n->set_name(name);
    for (auto& i : in) n->add_input(i);
    for (auto& o : out) n->add_output(o);
    return n;
  }
  static void attr_i(onnx::NodeProto* n, const char* a, int64_t v) {
    auto* x = n->add_attribute();
    x->set_name(a);
    x->set_type(onnx::AttributeProto::INT);
    x->set_i(v);
  }
  std::string tmp() { return "t" + std::to_string(k++); }
  std::string linear(const std::string& nm, const nerf::Dense& d, const std::string& x) {
    const std::string y = tmp();
    if (!matmul) {
      std::vector<float> w(d.W.data(), d.W.data() + d.W.size());  // out × in, row-major
      auto* n = node("Gemm", {x, init(nm + ".weight", {d.out(), d.in()}, w), init(nm + ".bias", {d.out()},
                                                                               {d.b.data(), d.b.data() + d.b.size()})},
                     {y}, "/" + nm + "/Gemm");
      attr_i(n, "transB", 1);
    } else {
      std::vector<float> wt(static_cast<size_t>(d.W.size()));
      for (int o = 0; o < d.out(); ++o)
        for (int i = 0; i < d.in(); ++i) wt[static_cast<size_t>(i * d.out() + o)] = d.W(o, i);
      const std::string mm = tmp();
      node("MatMul", {x, init(nm + ".weight_t", {d.in(), d.out()}, wt)}, {mm}, "/" + nm + "/MatMul");
      node("Add", {mm, init(nm + ".bias", {d.out()}, {d.b.data(), d.b.data() + d.b.size()})}, {y}, "/" + nm + "/Add");
    }
    return y;
  }
  std::string act(const std::string& nm, const std::string& x, float alpha) {
    const std::string r = tmp(), c = tmp();
    node("Relu", {x}, {r}, "/" + nm + "/Relu");
    node("Clip", {r, init(nm + ".lo", {}, {0.f}), init(nm + ".alpha", {}, {alpha})}, {c}, "/" + nm + "/Clip");
    return c;
  }
};

onnx::ModelProto export_onnx(const Net& n, bool matmul, bool slice) {
  OnnxBuilder b;
  b.matmul = matmul;
  b.slice = slice;
  const int nx = n.pe.n_x(), nd = n.pe.n_d();
  auto* in = b.g->add_input();
  in->set_name("x");
  auto* sh = in->mutable_type()->mutable_tensor_type();
  sh->set_elem_type(onnx::TensorProto::FLOAT);
  sh->mutable_shape()->add_dim()->set_dim_param("N");
  sh->mutable_shape()->add_dim()->set_dim_value(nx + nd);
  if (!slice) {
    auto* s = b.node("Split", {"x", b.init_i64("split_sizes", {nx, nd})}, {"pts", "views"}, "/Split");
    OnnxBuilder::attr_i(s, "axis", -1);
  } else {
    b.node("Slice", {"x", b.init_i64("s0", {0}), b.init_i64("e0", {nx}), b.init_i64("a0", {-1})}, {"pts"}, "/Slice");
    b.node("Slice", {"x", b.init_i64("s1", {nx}), b.init_i64("e1", {INT64_MAX}), b.init_i64("a1", {-1})}, {"views"},
           "/Slice_1");
  }
  std::string h = "pts";
  size_t ai = 0;
  for (size_t t = 0; t < n.net.trunk.size(); ++t) {
    const std::string nm = "pts_linears." + std::to_string(t);
    if (t > 0 && static_cast<int>(t) == n.net.cfg.d1) {
      const std::string c = b.tmp();
      OnnxBuilder::attr_i(b.node("Concat", {"pts", h}, {c}, "/Concat_skip"), "axis", -1);
      h = c;
    }
    h = b.act(nm, b.linear(nm, n.net.trunk[t], h), n.net.alpha[ai++]);
  }
  const std::string alpha = b.linear("alpha_linear", n.net.sigma, h);
  std::string f = b.linear("feature_linear", n.net.feature, h);
  if (n.net.cfg.relu_feature) f = b.act("feature", f, n.net.alpha[ai++]);
  const std::string hv = b.tmp();
  OnnxBuilder::attr_i(b.node("Concat", {f, "views"}, {hv}, "/Concat_views"), "axis", -1);
  const std::string v = b.act("views_linears.0", b.linear("views_linears.0", n.net.view, hv), n.net.alpha[ai++]);
  const std::string rgb = b.linear("rgb_linear", n.net.rgb, v);
  const std::string srgb = b.tmp();
  b.node("Sigmoid", {rgb}, {srgb}, "/Sigmoid");
  OnnxBuilder::attr_i(b.node("Concat", {srgb, alpha}, {"out"}, "/Concat_out"), "axis", -1);
  b.g->add_output()->set_name("out");
  return b.m;
}

Eigen::MatrixXd calib_inputs(const nerf::PEConfig& pe, int n) {
  std::mt19937 g(9);
  std::uniform_real_distribution<float> U(-1.5f, 1.5f);
  Eigen::MatrixXd m(n, pe.n_x() + pe.n_d());
  std::vector<float> gx(static_cast<size_t>(pe.n_x())), gd(static_cast<size_t>(pe.n_d()));
  for (int s = 0; s < n; ++s) {
    float x[3] = {U(g), U(g), U(g)}, d[3] = {U(g), U(g), U(g)};
    nerf::encode(x, pe.lx, pe.identity, gx.data());
    nerf::encode(d, pe.ld, pe.identity, gd.data());
    for (int i = 0; i < pe.n_x(); ++i) m(s, i) = gx[static_cast<size_t>(i)];
    for (int i = 0; i < pe.n_d(); ++i) m(s, pe.n_x() + i) = gd[static_cast<size_t>(i)];
  }
  return m;
}

std::string program_bytes(const ir::Graph& g, const nerf::PEConfig& pe) {
  passes::ConvertSpec spec;
  spec.T = 32;
  spec.t_temp = 16;
  auto r = frontends::convert_graphs({g}, {calib_inputs(pe, 256)}, spec, {{"pe", {{"lx", pe.lx}, {"ld", pe.ld}}}});
  return isa::serialize_program(passes::compile_snn(r.snn, test::test_arch()));
}

TEST(GraphIr, FoldLinearIsExactAndVerifierCatchesErrors) {
  ir::Graph g;
  g.name = "t";
  g.n_inputs = 2;
  ir::GNode in;
  in.kind = ir::OpKind::INPUT;
  in.name = "x";
  in.width = 2;
  const int x = g.add(in);
  auto lin = [&](const char* nm, int src, Eigen::MatrixXd W, Eigen::VectorXd b) {
    ir::GNode l;
    l.kind = ir::OpKind::LINEAR;
    l.name = nm;
    l.in = {src};
    l.width = static_cast<int>(W.rows());
    l.W = W;
    l.b = b;
    return g.add(l);
  };
  Eigen::MatrixXd Wa(3, 2), Wb(1, 3);
  Wa << 1, 2, 3, 4, 5, 6;
  Wb << 1, -1, 2;
  const int a = lin("a", x, Wa, Eigen::Vector3d(1, 0, -1));
  const int b = lin("b", a, Wb, Eigen::VectorXd::Constant(1, 0.5));
  ir::GNode h;
  h.kind = ir::OpKind::HEAD;
  h.head = "sigma";
  h.name = "sigma";
  h.in = {b};
  h.width = 1;
  g.add(h);
  EXPECT_THAT(error_of([&] { ir::verify(g, "t"); }), HasSubstr("0 rgb heads"));
  EXPECT_EQ(passes::fold_linear(g), 1);
  ASSERT_EQ(g.nodes.size(), 3u);  // input, folded linear, head
  const auto& f = g.nodes[1];
  // W' = Wb·Wa = [1·1−3+2·5, 2−4+12] = [8, 10]; b' = Wb·ba + bb = 1 − 0 − 2 + 0.5 = −0.5
  EXPECT_DOUBLE_EQ(f.W(0, 0), 8);
  EXPECT_DOUBLE_EQ(f.W(0, 1), 10);
  EXPECT_DOUBLE_EQ(f.b(0), -0.5);
  EXPECT_THAT(ir::to_text(g), HasSubstr("linear b(%0) width 1"));
}

TEST(Frontends, NativeMatchesTheConverterLayout) {
  // The native graph after fold + mark_spiking gives the same layers as passes::ann_graph.
  const Net n = small_net();
  ir::Graph g = frontends::graph_from_network(n.net, n.pe, "coarse");
  EXPECT_EQ(passes::fold_linear(g), 1);
  frontends::mark_spiking(g);
  const auto mine = frontends::to_ann_graph(g, "coarse", true);
  const auto ref = passes::ann_graph(n.net, n.pe, "coarse");
  ASSERT_EQ(mine.net.layers.size(), ref.net.layers.size());
  for (size_t l = 0; l < ref.net.layers.size(); ++l) {
    const auto& A = mine.net.layers[l];
    const auto& B = ref.net.layers[l];
    EXPECT_EQ(A.name, B.name);
    EXPECT_EQ(A.kind, B.kind);
    ASSERT_EQ(A.src.size(), B.src.size()) << A.name;
    for (size_t s = 0; s < A.src.size(); ++s) {
      EXPECT_EQ(A.src[s].src, B.src[s].src);
      EXPECT_EQ(A.src[s].layer, B.src[s].layer);
      EXPECT_EQ(A.src[s].begin, B.src[s].begin);
      EXPECT_EQ(A.src[s].n, B.src[s].n);
    }
    EXPECT_LT((A.W - B.W).cwiseAbs().maxCoeff(), 1e-12) << A.name;
    EXPECT_LT((A.b - B.b).cwiseAbs().maxCoeff(), 1e-12) << A.name;
    EXPECT_EQ(mine.alpha[l], ref.alpha[l]);
  }
  EXPECT_EQ(mine.net.groups.size(), ref.net.groups.size());
}

TEST(Frontends, OnnxAndNativeGiveBitIdenticalPrograms) {
  for (bool relu_feature : {false, true}) {
    const Net n = small_net(relu_feature);
    const std::string native = program_bytes(frontends::graph_from_network(n.net, n.pe, "native"), n.pe);
    for (int variant = 0; variant < 3; ++variant) {
      const auto m = export_onnx(n, variant == 1, variant == 2);
      const std::string onnx = program_bytes(frontends::graph_from_onnx(m, n.pe, "m.onnx", ""), n.pe);
      EXPECT_EQ(onnx, native) << "variant " << variant << " relu_feature " << relu_feature;
    }
  }
}

TEST(Frontends, GraphEvalOfOnnxMatchesTheTrainerForward) {
  // `spikenerf convert --onnx` renders its calibration samples through graph_eval; its raw
  // outputs must be the trained network's (nerf::forward, float) up to float rounding.
  for (bool relu_feature : {false, true}) {
    const Net n = small_net(relu_feature);
    const auto eval = frontends::graph_eval({frontends::graph_from_onnx(export_onnx(n, true, false), n.pe, "m.onnx", "")});
    const Eigen::MatrixXd x = calib_inputs(n.pe, 64);
    const nerf::MatrixXf gx = x.leftCols(n.pe.n_x()).cast<float>(), gd = x.rightCols(n.pe.n_d()).cast<float>();
    const nerf::MatrixXf got = eval(0, gx, gd), want = nerf::forward(n.net, gx, gd);
    ASSERT_EQ(got.rows(), 64);
    ASSERT_EQ(got.cols(), 4);
    EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-4f * (1.f + want.cwiseAbs().maxCoeff())) << relu_feature;
    EXPECT_GT(want.cwiseAbs().maxCoeff(), 0.1f);  // not trivially zero
    EXPECT_THAT(error_of([&] { eval(1, gx, gd); }), HasSubstr("network 1 requested, 1 given"));
  }
  const Net n = small_net();
  // Eq. 22 of the unfolded graph is the trainer's count.
  EXPECT_EQ(frontends::graph_macs(frontends::graph_from_network(n.net, n.pe, "x")), nerf::macs_per_sample(n.net));
}

TEST(Frontends, OnnxFileLoadsAndRejectsBadInput) {
  const Net n = small_net();
  const auto dir = std::filesystem::temp_directory_path() / "spikenerf_test_onnx";
  std::filesystem::create_directories(dir / "model");
  const std::string path = (dir / "model" / "m.onnx").string();
  auto m = export_onnx(n, false, false);
  write_file_atomic(path, m.SerializeAsString());
  EXPECT_EQ(frontends::load_onnx(path, n.pe).nodes.size(),
            frontends::graph_from_onnx(m, n.pe, "x", "").nodes.size());
  // Unsupported op: its name, the node and the supported list.
  auto bad = m;
  bad.mutable_graph()->mutable_node(2)->set_op_type("LeakyRelu");
  EXPECT_THAT(error_of([&] { frontends::graph_from_onnx(bad, n.pe, "m.onnx", ""); }),
              HasSubstr("node 2 '/pts_linears.0/Relu' (LeakyRelu): unsupported op LeakyRelu (supported: Gemm, MatMul"));
  // External data outside the model folder is refused; inside it is read.
  write_file_atomic((dir / "w.bin").string(), std::string(16 * 15 * 4, '\0'));
  bad = m;
  auto* t = bad.mutable_graph()->mutable_initializer(1);
  ASSERT_EQ(t->name(), "pts_linears.0.weight");
  t->clear_raw_data();
  t->set_data_location(onnx::TensorProto::EXTERNAL);
  auto* kv = t->add_external_data();
  kv->set_key("location");
  kv->set_value("../w.bin");
  write_file_atomic(path, bad.SerializeAsString());
  EXPECT_THAT(error_of([&] { frontends::load_onnx(path, n.pe); }), HasSubstr("is outside the model folder"));
  kv->set_value("/etc/passwd");
  write_file_atomic(path, bad.SerializeAsString());
  EXPECT_THAT(error_of([&] { frontends::load_onnx(path, n.pe); }), HasSubstr("must be a relative path"));
  // A symlink inside the folder that points out of it (to a file, or a folder) is outside too.
  std::filesystem::remove(dir / "model" / "evil.bin");
  std::filesystem::remove(dir / "model" / "up");
  std::filesystem::create_symlink(dir / "w.bin", dir / "model" / "evil.bin");
  std::filesystem::create_directory_symlink(dir, dir / "model" / "up");
  for (const char* loc : {"evil.bin", "up/w.bin", "up/model/../w.bin"}) {
    kv->set_value(loc);
    write_file_atomic(path, bad.SerializeAsString());
    EXPECT_THAT(error_of([&] { frontends::load_onnx(path, n.pe); }), HasSubstr("is outside the model folder")) << loc;
  }
  std::filesystem::copy_file(dir / "w.bin", dir / "model" / "w.bin", std::filesystem::copy_options::overwrite_existing);
  kv->set_value("w.bin");
  write_file_atomic(path, bad.SerializeAsString());
  const auto g = frontends::load_onnx(path, n.pe);  // zero weights, read from the folder
  bool found = false;
  for (const auto& x : g.nodes)
    if (x.name == "/pts_linears.0/Gemm") found = x.W.cwiseAbs().maxCoeff() == 0.0;
  EXPECT_TRUE(found);
  // Offsets and lengths must be non-negative integers that fit the file (fuzz_onnx found
  // std::stoll's exception escaping, and offset + length could overflow).
  for (auto [key, val, msg] : {std::tuple{"offset", "12x", "is not a non-negative integer"},
                               std::tuple{"offset", "-1", "is not a non-negative integer"},
                               std::tuple{"length", "99999999999999999999", "is not a non-negative integer"},
                               std::tuple{"length", "9223372036854775807", "outside"},
                               std::tuple{"offset", "4096", "outside"}}) {
    auto m2 = bad;
    auto* kv2 = m2.mutable_graph()->mutable_initializer(1)->add_external_data();
    kv2->set_key(key);
    kv2->set_value(val);
    write_file_atomic(path, m2.SerializeAsString());
    EXPECT_THAT(error_of([&] { frontends::load_onnx(path, n.pe); }), HasSubstr(msg)) << key << "=" << val;
  }
  write_file_atomic(path, "not a protobuf at all \xff\xff\xff");
  EXPECT_THAT(error_of([&] { frontends::load_onnx(path, n.pe); }), HasSubstr("m.onnx"));
  std::filesystem::remove_all(dir);
}

// fuzz_onnx: a Slice index of INT64_MAX (exact in int64, 2^63 once read as a double) was cast
// back to int64 out of range (UBSan, compiler/frontends/onnx.cpp). Every index constant is now
// clamped before the cast, and an empty index tensor or a missing opset-9 attribute is an Error.
TEST(FuzzRegression, OnnxHugeOrEmptySliceIndicesAreErrors) {
  const Net n = small_net();
  const auto good = export_onnx(n, false, true);
  auto with = [&](const std::string& name, std::vector<int64_t> v) {
    auto m = good;
    for (auto& t : *m.mutable_graph()->mutable_initializer())
      if (t.name() == name) {
        t.clear_int64_data();
        t.clear_dims();
        t.add_dims(static_cast<int64_t>(v.size()));
        for (auto x : v) t.add_int64_data(x);
      }
    return m;
  };
  // INT64_MAX as the end means "to the end" (the views slice already says so): the same graph.
  EXPECT_EQ(frontends::graph_from_onnx(with("e1", {INT64_MAX}), n.pe, "m", "").nodes.size(),
            frontends::graph_from_onnx(good, n.pe, "m", "").nodes.size());
  EXPECT_THAT(error_of([&] { frontends::graph_from_onnx(with("s1", {INT64_MAX}), n.pe, "m", ""); }),
              HasSubstr("empty slice"));
  EXPECT_THAT(error_of([&] { frontends::graph_from_onnx(with("a1", {INT64_MIN}), n.pe, "m", ""); }),
              HasSubstr("only the feature axis"));
  EXPECT_THAT(error_of([&] { frontends::graph_from_onnx(with("s0", {}), n.pe, "m", ""); }),
              HasSubstr("is an empty tensor"));
  auto step = good;
  for (auto& nd : *step.mutable_graph()->mutable_node())
    if (nd.name() == "/Slice") nd.add_input("st");
  auto* t = step.mutable_graph()->add_initializer();
  t->set_name("st");
  t->set_data_type(onnx::TensorProto::INT64);
  t->add_dims(1);
  t->add_int64_data(INT64_MAX);
  EXPECT_THAT(error_of([&] { frontends::graph_from_onnx(step, n.pe, "m", ""); }), HasSubstr("only 1 is supported"));
  // The node named `node` keeps only its data input and gets an INTS attribute instead.
  auto as_attribute = [](onnx::ModelProto m, const std::string& node, const char* name, std::vector<int64_t> v) {
    for (auto& nd : *m.mutable_graph()->mutable_node())
      if (nd.name() == node) {
        while (nd.input_size() > 1) nd.mutable_input()->RemoveLast();
        auto* a = nd.add_attribute();
        a->set_name(name);
        a->set_type(onnx::AttributeProto::INTS);
        for (auto x : v) a->add_ints(x);
      }
    return m;
  };
  // Opset-9 Slice (attributes) without "ends".
  EXPECT_THAT(error_of([&] { frontends::graph_from_onnx(as_attribute(good, "/Slice", "starts", {0}), n.pe, "m", ""); }),
              HasSubstr("attribute 'ends' missing"));
  // Split sizes near INT64_MAX (as an attribute, which is not clamped) must not overflow the
  // running offset.
  const auto split = as_attribute(export_onnx(n, false, false), "/Split", "split", {1, INT64_MAX});
  EXPECT_THAT(error_of([&] { frontends::graph_from_onnx(split, n.pe, "m", ""); }), HasSubstr("split sizes exceed"));
  // A node without inputs or outputs (fuzz_onnx: a Relu read input 0 of an empty list).
  for (const bool drop_inputs : {true, false}) {
    auto m = good;
    for (auto& nd : *m.mutable_graph()->mutable_node())
      if (nd.op_type() == "Relu") {
        if (drop_inputs) nd.clear_input();
        else nd.clear_output();
        break;
      }
    EXPECT_THAT(error_of([&] { frontends::graph_from_onnx(m, n.pe, "m", ""); }),
                HasSubstr(drop_inputs ? "the node has no input" : "the node has no output"));
  }
}

}  // namespace
}  // namespace spikenerf
