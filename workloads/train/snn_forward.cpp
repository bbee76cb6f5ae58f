#include "workloads/train/snn_forward.hpp"

#include "workloads/io/error.hpp"
#include "workloads/nerf/volrend.hpp"

#include <algorithm>
#include <cmath>

namespace spikenerf::train {

using nerf::MatrixX;
using nerf::VectorX;

void input_lambdas(const nerf::PEConfig& pe, const nerf::MatrixXf& gx, const nerf::MatrixXf& gd, SnnForwardSpec& spec) {
  auto one = [&](const nerf::MatrixXf& g, std::vector<double>& lam) {
    lam.assign(static_cast<size_t>(g.cols()), 1.0);
    if (g.rows() == 0) return;
    if (pe.identity) {
      const double m = g.leftCols(std::min<Eigen::Index>(3, g.cols())).cwiseAbs().maxCoeff();
      for (Eigen::Index i = 0; i < std::min<Eigen::Index>(3, g.cols()); ++i) lam[static_cast<size_t>(i)] = m > 0 ? m : 1.0;
    } else {
      const double m = g.cwiseAbs().maxCoeff();
      for (auto& l : lam) l = std::max(1.0, m);
    }
  };
  one(gx, spec.lambda_x);
  one(gd, spec.lambda_d);
}

namespace {

constexpr double kRateOne = 2147483648.0;  // 2^31: a Rate of 2^31 is rate 1
constexpr int64_t kRateMax = 2147483647;

// x/λ as the encoder's Rate magnitude and sign: round half away from zero of x/λ·2^31, clamped to
// ±(2^31 − 1) (compiler/isa/numerics.hpp's to_rate, restated here: workloads precede compiler).
inline int64_t rate_of(double x_over_lambda) {
  const double r = std::round(x_over_lambda * kRateOne);
  if (!(r > -static_cast<double>(kRateMax))) return -kRateMax;
  if (!(r < static_cast<double>(kRateMax))) return kRateMax;
  return static_cast<int64_t>(r);
}

// Input spike trains (T·n) × cols, row t·n + s (step-major), from Rates q (n × cols): with the
// deterministic encoder the count after t steps is floor(t·|q|/2^31); Poisson fires with
// probability |q|/2^31 per step. `dec` gets λ·count/T (the decoded input).
template <typename S>
void encode(const std::vector<int64_t>& q, Eigen::Index n, Eigen::Index cols, const std::vector<double>& lam,
            const SnnForwardSpec& sp, uint64_t stream, MatrixX<S>& spikes, MatrixX<S>& dec) {
  const int T = sp.T;
  spikes.setZero(static_cast<Eigen::Index>(T) * n, cols);
  dec.setZero(n, cols);
  for (Eigen::Index s = 0; s < n; ++s)
    for (Eigen::Index i = 0; i < cols; ++i) {
      const int64_t qi = q[static_cast<size_t>(s * cols + i)];
      const uint64_t mag = static_cast<uint64_t>(qi < 0 ? -qi : qi);
      if (mag == 0) continue;
      const S sign = qi < 0 ? S(-1) : S(1);
      int64_t cnt = 0;
      for (int t = 1; t <= T; ++t) {
        bool fire;
        if (sp.poisson) {
          const uint64_t h = nerf::splitmix64(sp.noise_seed ^ nerf::splitmix64(stream ^ nerf::splitmix64(
                                                  (static_cast<uint64_t>(s) << 32) ^ (static_cast<uint64_t>(i) << 16) ^ static_cast<uint64_t>(t))));
          fire = (h >> 33) < mag;
        } else {
          fire = ((static_cast<uint64_t>(t) * mag) >> 31) > ((static_cast<uint64_t>(t - 1) * mag) >> 31);
        }
        if (fire) {
          spikes(static_cast<Eigen::Index>(t - 1) * n + s, i) = sign;
          ++cnt;
        }
      }
      dec(s, i) = static_cast<S>(lam[static_cast<size_t>(i)] * static_cast<double>(sign * S(cnt)) / T);
    }
}

template <typename S>
std::vector<int64_t> rates(const MatrixX<S>& x, const std::vector<double>& lam) {
  std::vector<int64_t> q(static_cast<size_t>(x.size()));
  for (Eigen::Index s = 0; s < x.rows(); ++s)
    for (Eigen::Index i = 0; i < x.cols(); ++i)
      q[static_cast<size_t>(s * x.cols() + i)] = rate_of(static_cast<double>(x(s, i)) / lam[static_cast<size_t>(i)]);
  return q;
}

// W (out × in) with column i scaled by scale[i] (the conversion's per-block factor λ_in/λ_l).
template <typename S>
MatrixX<S> scaled(const MatrixX<S>& W, const std::vector<double>& scale) {
  MatrixX<S> r = W;
  for (Eigen::Index i = 0; i < W.cols(); ++i) r.col(i) *= static_cast<S>(scale[static_cast<size_t>(i)]);
  return r;
}

// The IF dynamics over T steps: `cur` ((T·n) × out, threshold units, bias included) becomes the
// spike trains (0/1; with `sgn` also −1: fire −1 when v < 0 while the net count is > 0, then
// v += 1, as the reference backend's signed layers); returns the net counts (n × out).
template <typename S>
MatrixX<S> integrate_fire(MatrixX<S>& cur, int T, Eigen::Index n, bool sgn) {
  const Eigen::Index out = cur.cols();
  MatrixX<S> v = MatrixX<S>::Zero(n, out), cnt = MatrixX<S>::Zero(n, out);
  for (int t = 0; t < T; ++t) {
    S* c = cur.data() + static_cast<Eigen::Index>(t) * n * out;
    S* vv = v.data();
    S* k = cnt.data();
    for (Eigen::Index j = 0; j < n * out; ++j) {
      const S z = vv[j] + c[j];
      if (z >= S(1)) {  // Eq. 7: equality fires
        vv[j] = z - S(1);  // Eq. 8: reset by subtraction
        c[j] = S(1);
        k[j] += S(1);
      } else if (sgn && z < S(0) && k[j] > S(0)) {
        vv[j] = z + S(1);
        c[j] = S(-1);
        k[j] -= S(1);
      } else {
        vv[j] = z;
        c[j] = S(0);
      }
    }
  }
  return cnt;
}

// cur = Σ_k A_k · B_kᵀ + b (rows), A_k spike trains, B_k normalised weight blocks.
template <typename S>
void currents(MatrixX<S>& cur, const std::vector<std::pair<const MatrixX<S>*, MatrixX<S>>>& blocks, const VectorX<S>& b) {
  bool first = true;
  for (const auto& [a, w] : blocks) {
    if (first)
      cur.noalias() = *a * w.transpose();
    else
      cur.noalias() += *a * w.transpose();
    first = false;
  }
  cur.rowwise() += b.transpose();
}

}  // namespace

template <typename S>
void snn_forward(const nerf::NetworkT<S>& net, const MatrixX<S>& gx, const MatrixX<S>& gd, const SnnForwardSpec& sp,
                 nerf::MlpCache<S>& c, MatrixX<S>& gx_dec, MatrixX<S>& gd_dec) {
  const int L = net.cfg.levels, T = sp.T;
  if (L <= 0) fail("tandem: the network is not QCFS (levels 0): train it with --act qcfs first");
  if (T < 1 || T > 65535) fail("tandem: T = {} (expected 1..65535)", T);
  if (static_cast<Eigen::Index>(sp.lambda_x.size()) != gx.cols() || static_cast<Eigen::Index>(sp.lambda_d.size()) != gd.cols())
    fail("tandem: {} / {} input λ for {} / {} inputs", sp.lambda_x.size(), sp.lambda_d.size(), gx.cols(), gd.cols());
  const Eigen::Index n = gx.rows();
  const size_t nt = net.trunk.size();
  const int d1 = net.cfg.d1;
  const S shift = S(0.5) / S(T);
  auto lam = [&](size_t i) { return static_cast<double>(net.alpha[i]); };
  auto ratio = [&](size_t cols, double num, double den) { return std::vector<double>(cols, num / den); };
  auto ratios = [&](const std::vector<double>& in, double den) {
    std::vector<double> r(in.size());
    for (size_t i = 0; i < in.size(); ++i) r[i] = in[i] / den;
    return r;
  };
  auto bias = [&](const VectorX<S>& b, double l) -> VectorX<S> {
    VectorX<S> r = b;
    for (Eigen::Index i = 0; i < r.size(); ++i) r[i] = static_cast<S>(static_cast<double>(b[i]) / l) + shift;
    return r;
  };
  c.h.resize(static_cast<size_t>(net.n_hidden()));
  c.z.resize(c.h.size());
  MatrixX<S> sx, sd, cur, prev_spk;
  encode(rates(gd, sp.lambda_d), n, gd.cols(), sp.lambda_d, sp, 2, sd, gd_dec);
  const bool need_sx = !sp.direct_input || (d1 > 0 && static_cast<size_t>(d1) < nt);
  if (need_sx) encode(rates(gx, sp.lambda_x), n, gx.cols(), sp.lambda_x, sp, 1, sx, gx_dec);

  // trunk
  for (size_t l = 0; l < nt; ++l) {
    const auto& D = net.trunk[l];
    const bool skip = l > 0 && static_cast<int>(l) == d1;
    MatrixX<S> cnt;
    if (l == 0 && sp.direct_input) {
      // The host's analog current per step, coded by the encoder as a rate in [0, 1].
      MatrixX<S> xc(n, gx.cols());
      MatrixX<S> xa(n, gx.cols());  // λ·clamp(x/λ): the value the current is computed from
      for (Eigen::Index s = 0; s < n; ++s)
        for (Eigen::Index i = 0; i < gx.cols(); ++i) {
          const double li = sp.lambda_x[static_cast<size_t>(i)];
          const double u = std::clamp(static_cast<double>(gx(s, i)) / li, -1.0, 1.0);
          xc(s, i) = static_cast<S>(u);
          xa(s, i) = static_cast<S>(li * u);
        }
      MatrixX<S> cc = xc * scaled(D.W, ratios(sp.lambda_x, lam(0))).transpose();
      cc.rowwise() += bias(D.b, lam(0)).transpose();
      std::vector<int64_t> q(static_cast<size_t>(cc.size()));
      for (Eigen::Index i = 0; i < cc.size(); ++i) q[static_cast<size_t>(i)] = rate_of(std::max(static_cast<double>(cc.data()[i]), 0.0));
      MatrixX<S> dec;
      encode(q, n, cc.cols(), std::vector<double>(static_cast<size_t>(cc.cols()), lam(0)), sp, 3, prev_spk, dec);
      c.h[0] = dec;
      // The backward has one γ(x) for trunk0 and the stage-2 layer: with a stage-2 layer it is
      // the coded γ(x) that layer reads (trunk0's weight gradient then sees it, not the analog
      // value, a difference below λ_g/T); without one it is the analog value.
      if (!need_sx) gx_dec = xa;
      c.z[0] = xa * D.W.transpose();
      c.z[0].rowwise() += D.b.transpose();
      continue;
    }
    std::vector<std::pair<const MatrixX<S>*, MatrixX<S>>> blocks;
    const Eigen::Index nx = gx.cols();
    if (l == 0) {
      blocks.emplace_back(&sx, scaled(D.W, ratios(sp.lambda_x, lam(0))));
    } else if (skip) {
      blocks.emplace_back(&sx, scaled(MatrixX<S>(D.W.leftCols(nx)), ratios(sp.lambda_x, lam(l))));
      blocks.emplace_back(&prev_spk, scaled(MatrixX<S>(D.W.rightCols(D.W.cols() - nx)),
                                            ratio(static_cast<size_t>(D.W.cols() - nx), lam(l - 1), lam(l))));
    } else {
      blocks.emplace_back(&prev_spk, scaled(D.W, ratio(static_cast<size_t>(D.W.cols()), lam(l - 1), lam(l))));
    }
    currents(cur, blocks, bias(D.b, lam(l)));
    cnt = integrate_fire(cur, T, n, sp.signed_spikes);
    prev_spk.swap(cur);
    c.h[l] = cnt * static_cast<S>(lam(l) / T);
    if (l == 0)
      nerf::dense_forward(D, gx_dec, static_cast<const MatrixX<S>*>(nullptr), c.z[l]);
    else if (skip)
      nerf::dense_forward(D, gx_dec, &c.h[l - 1], c.z[l]);
    else
      nerf::dense_forward(D, c.h[l - 1], static_cast<const MatrixX<S>*>(nullptr), c.z[l]);
  }
  const size_t top = nt - 1, fi = nt, vi = net.cfg.relu_feature ? nt + 1 : nt;
  const MatrixX<S>& htop = c.h[top];
  // σ (OUT, precise decoding: b + W·h)
  MatrixX<S> tmp;
  c.out.resize(n, 4);
  nerf::dense_forward(net.sigma, htop, static_cast<const MatrixX<S>*>(nullptr), tmp);
  c.out.col(0) = tmp.col(0);
  // feature and view
  const int fw = net.feature.out();
  const MatrixX<S> Wvf = net.view.W.leftCols(fw), Wvd = net.view.W.rightCols(net.view.W.cols() - fw);
  std::vector<std::pair<const MatrixX<S>*, MatrixX<S>>> vblocks;
  MatrixX<S> fspk;
  VectorX<S> vb = net.view.b;
  if (net.cfg.relu_feature) {
    std::vector<std::pair<const MatrixX<S>*, MatrixX<S>>> fb;
    fb.emplace_back(&prev_spk, scaled(net.feature.W, ratio(static_cast<size_t>(net.feature.W.cols()), lam(top), lam(fi))));
    currents(cur, fb, bias(net.feature.b, lam(fi)));
    const MatrixX<S> cnt = integrate_fire(cur, T, n, sp.signed_spikes);
    fspk.swap(cur);
    c.h[fi] = cnt * static_cast<S>(lam(fi) / T);
    nerf::dense_forward(net.feature, htop, static_cast<const MatrixX<S>*>(nullptr), c.z[fi]);
    vblocks.emplace_back(&fspk, scaled(Wvf, ratio(static_cast<size_t>(fw), lam(fi), lam(vi))));
  } else {
    // Folded (compiler/passes ann_graph): W' = W_vf·W_f, b' = W_vf·b_f + b_v, reading trunk spikes.
    nerf::dense_forward(net.feature, htop, static_cast<const MatrixX<S>*>(nullptr), c.feature);
    const MatrixX<S> Wfold = Wvf * net.feature.W;
    vb = Wvf * net.feature.b + net.view.b;
    vblocks.emplace_back(&prev_spk, scaled(Wfold, ratio(static_cast<size_t>(Wfold.cols()), lam(top), lam(vi))));
  }
  vblocks.emplace_back(&sd, scaled(Wvd, ratios(sp.lambda_d, lam(vi))));
  currents(cur, vblocks, bias(vb, lam(vi)));
  const MatrixX<S> vcnt = integrate_fire(cur, T, n, sp.signed_spikes);
  c.h[vi] = vcnt * static_cast<S>(lam(vi) / T);
  const MatrixX<S>& feat = net.cfg.relu_feature ? c.h[fi] : c.feature;
  nerf::dense_forward(net.view, feat, &gd_dec, c.z[vi]);
  nerf::dense_forward(net.rgb, c.h[vi], static_cast<const MatrixX<S>*>(nullptr), tmp);
  c.out.rightCols(3) = tmp;
}

template <typename S>
std::vector<MatrixX<S>> tandem_offsets(const nerf::NetworkT<S>& net, const nerf::MlpCache<S>& c) {
  std::vector<MatrixX<S>> o(c.h.size());
  for (size_t l = 0; l < c.h.size(); ++l) {
    const S lam = net.alpha[l];
    o[l].resize(c.h[l].rows(), c.h[l].cols());
    for (Eigen::Index i = 0; i < c.h[l].size(); ++i)
      o[l].data()[i] = (c.h[l].data()[i] - nerf::qcfs_unit(c.z[l].data()[i], lam, net.cfg.levels, true)) / lam;
  }
  return o;
}

template void snn_forward<float>(const nerf::NetworkT<float>&, const MatrixX<float>&, const MatrixX<float>&,
                                 const SnnForwardSpec&, nerf::MlpCache<float>&, MatrixX<float>&, MatrixX<float>&);
template void snn_forward<double>(const nerf::NetworkT<double>&, const MatrixX<double>&, const MatrixX<double>&,
                                  const SnnForwardSpec&, nerf::MlpCache<double>&, MatrixX<double>&, MatrixX<double>&);
template std::vector<MatrixX<float>> tandem_offsets<float>(const nerf::NetworkT<float>&, const nerf::MlpCache<float>&);
template std::vector<MatrixX<double>> tandem_offsets<double>(const nerf::NetworkT<double>&, const nerf::MlpCache<double>&);

}  // namespace spikenerf::train
