#include "sim/reference/layer_probe.hpp"

#include "sim/reference/reference_backend.hpp"

#include <algorithm>

namespace spikenerf::sim {

namespace {
std::vector<int> widths(const ir::SnnNetwork& net) {
  std::vector<int> w;
  if (net.has_direct()) w.push_back(net.direct.n_out);
  for (const auto& L : net.layers) w.push_back(L.n_out);
  return w;
}
}  // namespace

uint64_t snn_layer_probe_runs(const ir::SnnModel& snn) {
  uint64_t runs = 0;
  for (int n : widths(snn.nets.at(0))) runs += static_cast<uint64_t>((n + 3) / 4);
  return runs;
}

std::vector<Eigen::MatrixXd> snn_layer_outputs(const ir::SnnModel& snn, const Eigen::MatrixXd& x,
                                               const std::function<void(uint64_t)>& on_probe) {
  const ir::SnnNetwork& net = snn.nets.at(0);
  const int shift = net.has_direct() ? 1 : 0;
  std::vector<float> xf;
  for (Eigen::Index s = 0; s < x.rows(); ++s)
    for (Eigen::Index i = 0; i < x.cols(); ++i) xf.push_back(static_cast<float>(x(s, i)));
  SampleBatch b;
  b.n_rays = static_cast<int>(x.rows());
  b.samples_per_ray = 1;
  b.n_inputs = static_cast<int>(x.cols());
  b.inputs = xf;
  b.delta.assign(static_cast<size_t>(x.rows()), 0.f);
  for (Eigen::Index s = 0; s < x.rows(); ++s) b.sample_id.push_back(static_cast<uint32_t>(s));
  const std::vector<int> w = widths(net);
  std::vector<Eigen::MatrixXd> out;
  for (size_t k = 0; k < w.size(); ++k) {
    const int n_out = w[k];
    out.emplace_back(x.rows(), n_out);
    ir::SnnSegment src;
    double lam = 1;
    bool is_if = true;
    if (shift && k == 0) {
      src = {ir::SegSource::INPUT, 0, net.n_raw_inputs(), n_out, "probe"};
      lam = net.direct.lambda;
    } else {
      const int l = static_cast<int>(k) - shift;
      const ir::SnnLayer& L = net.layers[static_cast<size_t>(l)];
      is_if = L.kind == ir::SnnLayerKind::IF;
      lam = L.lambda;
      src = {ir::SegSource::LAYER, l, 0, n_out, "probe"};
    }
    for (int j0 = 0; j0 < n_out; j0 += 4) {
      const int cnt = std::min(4, n_out - j0);
      ir::SnnModel m = snn;
      auto& mn = m.nets[0];
      if (m.nets.size() > 1) m.nets.resize(1);
      ir::SnnLayer p;
      p.name = "probe";
      p.kind = ir::SnnLayerKind::OUT;
      p.n_out = 4;
      if (is_if) {
        p.src = {src};
        p.W = ir::MatrixXd::Zero(n_out, 4);
        p.b = Eigen::VectorXd::Zero(4);
        for (int o = 0; o < cnt; ++o) p.W(j0 + o, o) = lam;
      } else {
        // An OUT layer cannot be a source: probe its inputs with its own weights.
        const ir::SnnLayer& L = mn.layers[k - static_cast<size_t>(shift)];
        p.src = L.src;
        p.W = ir::MatrixXd::Zero(L.W.rows(), 4);
        p.b = Eigen::VectorXd::Zero(4);
        for (int o = 0; o < cnt; ++o) {
          p.W.col(o) = L.W.col(j0 + o);
          p.b(o) = L.b(j0 + o);
        }
      }
      mn.layers.push_back(p);
      const int pi = static_cast<int>(mn.layers.size()) - 1;
      mn.out = {pi, 0, pi, 1};
      ReferenceOptions ro;
      ro.t_temp = m.T;  // no ETS: every sample runs T steps
      const auto r = ReferenceBackend(m, ro).run(b);
      for (Eigen::Index s = 0; s < x.rows(); ++s)
        for (int o = 0; o < cnt; ++o) out[k](s, j0 + o) = r.values[static_cast<size_t>(s * 4 + o)];
      if (on_probe) on_probe(static_cast<uint64_t>(x.rows()));
    }
  }
  return out;
}

}  // namespace spikenerf::sim
