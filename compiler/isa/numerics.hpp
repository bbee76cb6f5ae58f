#pragma once
// The fixed-point primitives of docs/numerics.md, written once. golden, systemc and the RTL
// testbench use these; the RTL implements the same formulas in snpu_pkg.sv.
#include <cmath>
#include <cstdint>
#include <limits>

namespace spikenerf::num {

using Weight = int16_t;
using Vmem = int32_t;
using Acc = int64_t;   // holds 48 significant bits
using Rate = int32_t;  // 2^31 = rate 1
using Delta = uint16_t;  // Q4.12
using LogTransmittance = uint64_t;

constexpr int kAccBits = 48;
constexpr int kDeltaFrac = 12;
constexpr int64_t kAccMax = (int64_t{1} << (kAccBits - 1)) - 1;
constexpr int64_t kAccMin = -(int64_t{1} << (kAccBits - 1));
constexpr uint64_t kLogTMax = (uint64_t{1} << 63) - 1;
constexpr int32_t kRateMax = std::numeric_limits<int32_t>::max();
constexpr uint32_t kRateOne = uint32_t{1} << 31;
constexpr int kMaxFanIn = 65535;
constexpr uint32_t kCountBits = 13;  // a signed IF neuron's net count c: a 13-bit register, + 1 wraps

inline int64_t vmem_max(int vmem_bits) { return (int64_t{1} << (vmem_bits - 1)) - 1; }
inline int64_t vmem_min(int vmem_bits) { return -(int64_t{1} << (vmem_bits - 1)); }
inline int64_t weight_max(int weight_bits) { return (int64_t{1} << (weight_bits - 1)) - 1; }
inline int64_t weight_min(int weight_bits) { return -(int64_t{1} << (weight_bits - 1)); }

// docs/isa.md, LAYER: the IF neuron update after its one saturation, z = sat_vmem(v + b + psum),
// V_th = thr = 2^F. Fires +1 on z ≥ thr (reset by subtraction); a signed neuron (`cnt`: its net
// count, nullptr for plain IF) also fires −1 on z < 0 while *cnt > 0 (v = z + thr, no clamp).
// Writes the new membrane to `v` and returns the spike (−1, 0, +1).
inline int if_fire(int64_t z, int64_t thr, Vmem& v, uint16_t* cnt) {
  if (z >= thr) {
    v = static_cast<Vmem>(z - thr);
    if (cnt) *cnt = static_cast<uint16_t>((*cnt + 1) & ((1u << kCountBits) - 1));
    return 1;
  }
  if (cnt && z < 0 && *cnt > 0) {
    v = static_cast<Vmem>(z + thr);
    --*cnt;
    return -1;
  }
  v = static_cast<Vmem>(z);
  return 0;
}

// Saturation, the one place it happens. Returns the clamped value and sets `saturated`.
inline int64_t sat(int64_t x, int64_t lo, int64_t hi, bool& saturated) {
  saturated = x < lo || x > hi;
  return x < lo ? lo : (x > hi ? hi : x);
}

// Round half away from zero, then clamp to [lo, hi]. NaN is the caller's error to reject.
inline int64_t round_clamp(double x, int64_t lo, int64_t hi) {
  // std::round is exactly half-away-from-zero for every double; floor(|x| + 0.5) is not
  // (0.49999999999999994 + 0.5 rounds to 1.0, and odd integers above 2^52 move).
  const double r = std::round(x);
  if (!(r > static_cast<double>(lo))) return lo;
  if (!(r < static_cast<double>(hi))) return hi;
  return static_cast<int64_t>(r);
}

inline Rate to_rate(double x_over_lambda) {
  return static_cast<Rate>(round_clamp(x_over_lambda * 2147483648.0, -kRateMax, kRateMax));
}
inline Delta to_delta(double delta) {
  return static_cast<Delta>(round_clamp(delta * (1 << kDeltaFrac), 0, 0xFFFF));
}

constexpr uint32_t mix(uint32_t h) {
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}
constexpr uint32_t hash(uint32_t seed, uint32_t s, uint32_t i, uint32_t t) {
  return mix(mix(mix(mix(seed) ^ s) ^ i) ^ t);
}

// Poisson: returns the signed spike of input `i` of sample `s` at step `t`.
constexpr int poisson_spike(uint32_t seed, uint32_t s, uint32_t i, uint32_t t, Rate q) {
  const uint32_t mag = q < 0 ? static_cast<uint32_t>(-static_cast<int64_t>(q)) : static_cast<uint32_t>(q);
  if ((hash(seed, s, i, t) >> 1) < mag) return q < 0 ? -1 : 1;
  return 0;
}
// Deterministic: an IF neuron fed |q| with threshold 2^31; `enc` is its state.
inline int deterministic_spike(uint32_t& enc, Rate q) {
  const uint32_t mag = q < 0 ? static_cast<uint32_t>(-static_cast<int64_t>(q)) : static_cast<uint32_t>(q);
  enc += mag;  // enc < 2^31 before, mag < 2^31: no wrap
  if (enc >= kRateOne) {
    enc -= kRateOne;
    return q < 0 ? -1 : 1;
  }
  return 0;
}

// ETS log-transmittance step: L + σq·δq, saturating at 2^63−1. σq ≤ 2^47, δq < 2^16.
inline LogTransmittance logt_add(LogTransmittance L, int64_t sigma_q, Delta d) {
  const unsigned __int128 s = static_cast<unsigned __int128>(L) +
                              static_cast<unsigned __int128>(static_cast<uint64_t>(sigma_q)) * d;
  return s > kLogTMax ? kLogTMax : static_cast<uint64_t>(s);
}

}  // namespace spikenerf::num
