# 22 nm, derived from 45 nm by stated scaling factors (no independent measurements).
# Assumption: energy ∝ C·V², C ∝ feature size (22/45 = 0.49), V 0.9 V → 0.8 V ((0.8/0.9)² = 0.79),
# so energy × 0.39; area ∝ feature² ((22/45)² = 0.24); wires (router hops) scale worse than
# gates: × 0.6; leakage power density rises in FinFET-less scaling: × 1.5.
node: 22nm
derived_from:
  node: 45nm
  energy_scale: 0.39
  area_scale: 0.24
  wire_energy_scale: 0.6
  leakage_scale: 1.5
  assumption: "energy ∝ C·V² with C ∝ L (0.49) and V 0.9→0.8 V (0.79); area ∝ L² (0.24); wires ×0.6; leakage density ×1.5"
