#include "sim/common/decode_output.hpp"

#include <cmath>

namespace spikenerf::sim {

double decode_output(num::Acc acc, uint16_t t_act, uint32_t thr_exp) {
  if (t_act == 0) return 0.0;
  return static_cast<double>(acc) / std::ldexp(static_cast<double>(t_act), static_cast<int>(thr_exp));
}

}  // namespace spikenerf::sim
