# 45 nm energy and area table. Units: energy "<x> fJ|pJ|nJ", area "<x> um2|mm2",
# power density "<x> uW/mm2|mW/mm2|W/mm2"; every number names its source.
# H14 = M. Horowitz, "Computing's energy problem (and what we can do about it)",
#       ISSCC 2014, Fig. 1.1.9 (45 nm, 0.9 V): energy and area per operation.
node: 45nm
source: "Horowitz ISSCC 2014 (45 nm, 0.9 V) for arithmetic and SRAM; assumptions named per entry"
int_add:
  - {bits: 8, energy: 0.03 pJ, area: 36 um2, source: "H14: 8b add 0.03 pJ, 36 um2"}
  - {bits: 32, energy: 0.1 pJ, area: 137 um2, source: "H14: 32b add 0.1 pJ, 137 um2"}
int_mult:
  - {bits: 8, energy: 0.2 pJ, area: 282 um2, source: "H14: 8b mult 0.2 pJ, 282 um2"}
  - {bits: 32, energy: 3.1 pJ, area: 3495 um2, source: "H14: 32b mult 3.1 pJ, 3495 um2"}
fp_add:
  - {bits: 16, energy: 0.4 pJ, area: 1360 um2, source: "H14: fp16 add 0.4 pJ, 1360 um2"}
  - {bits: 32, energy: 0.9 pJ, area: 4184 um2, source: "H14: fp32 add 0.9 pJ, 4184 um2"}
fp_mult:
  - {bits: 16, energy: 1.1 pJ, area: 1640 um2, source: "H14: fp16 mult 1.1 pJ, 1640 um2"}
  - {bits: 32, energy: 3.7 pJ, area: 7700 um2, source: "H14: fp32 mult 3.7 pJ, 7700 um2"}
comparator:
  - {bits: 8, energy: 0.03 pJ, area: 36 um2, source: "assumption: a comparator is a subtractor, = H14 8b add"}
  - {bits: 32, energy: 0.1 pJ, area: 137 um2, source: "assumption: a comparator is a subtractor, = H14 32b add"}
register_file:
  # One register file of `size` (a lane's psum/weight registers, the spike FIFO): energy per bit
  # is interpolated log-log in size between `read`/`write` (this size) and `large`, and scales as
  # sqrt(size) outside them (bitline/wordline length, the same rule as below the smallest SRAM).
  size: 64 B
  read: {bits: 32, energy: 0.12 pJ, area: 60 um2, source: "assumption: one 32b access of a 16-entry (64 B) latch RF ≈ 1.2 × H14 32b add; area per 32b word from 6 latches/bit"}
  write: {bits: 32, energy: 0.15 pJ, area: 60 um2, source: "assumption: write ≈ 1.25 × read (drives the full word)"}
  large:
    size: 512 B
    width_bits: 16
    read: 0.83 pJ
    write: 1.0 pJ
    source: "Eyeriss (Chen, Emer, Sze, ISCA 2016, normalized energy: RF 0.5 KB = 1× a 16b MAC, NoC 2×, 100-500 KB buffer 6×, DRAM 200×): a 0.5 KB RF 16b read = H14 16b mult (0.78 pJ, bits² between 8b and 32b) + 32b add (0.1 pJ) ≈ 0.83 pJ at 45 nm; write = 1.2 × read (assumption)"
sram:
  - {size: 8 KiB, width_bits: 64, read: 10 pJ, write: 12 pJ, source: "H14: 8 KB cache 64b read 10 pJ; write = 1.2 × read (assumption, CACTI-typical ratio)"}
  - {size: 32 KiB, width_bits: 64, read: 20 pJ, write: 24 pJ, source: "H14: 32 KB cache 64b read 20 pJ; write = 1.2 × read (assumption)"}
  - {size: 1 MiB, width_bits: 64, read: 100 pJ, write: 120 pJ, source: "H14: 1 MB cache 64b read 100 pJ; write = 1.2 × read (assumption)"}
sram_area:
  per_bit: 0.7 um2
  source: "Intel 45 nm 6T cell 0.346 um2 (Mistry et al., IEDM 2007) at ~50% array efficiency (periphery, assumption)"
rng_hash:
  energy: 25.2 pJ
  area: 28000 um2
  source: "derived: the hash is 4 mix rounds × 2 constant 32b mults (8 × H14 32b mult 3.1 pJ) + 12 xor-shifts (~0.4 pJ); area 8 × 3495 um2. Upper bound: constant multipliers are cheaper than general ones"
lut:
  energy: 2.5 pJ
  area: 3600 um2
  source: "assumption: 256 × 16b ROM/LUT read, H14 8 KB SRAM 64b (10 pJ) scaled by sqrt(512 B / 8 KiB) and 16/64 bits; area 4096 bits × 0.7 um2 + 25% decode"
router_hop:
  energy: 3.5 pJ
  area: 5000 um2
  source: "assumption: Loihi (Davies et al., IEEE Micro 2018) reports 3.0-4.0 pJ per tile hop of a spike packet at 14 nm; wire-dominated, kept unscaled at 45 nm (a lower bound); area of one router port (buffers + crossbar slice) assumed"
leakage:
  power_density: 20 mW/mm2
  source: "assumption: 45 nm general-purpose logic+SRAM static power of ~0.02 W/mm2 at 25 C (order of magnitude of published 45 nm LP/GP leakage)"
