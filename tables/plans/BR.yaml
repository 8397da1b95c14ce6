# Plan BR: the Brazilian grid behind table 4's K_B (eq. 11: sigma_t = sigma_cn * RR * K_B).
# The paper takes K_B from the authors' earlier work (ref. [10]) and gives no run list; we use table 4's
# K_B grid (7 Rmin x 8 ratios = 56 geometries) and plan A's five sigma_cn, so K_B and K_D compare run for run.
plan: BR
title: "Brazilian disc: K_B per geometry (table 4)"
test: brazilian
count: 280   # runs this file expands to (paper.count is the paper's)
paper:
  text: "K_B from Brazilian tests of ref. [10]; no count given"
  count: null
  feeds: [table04]
fixed: {kk: 3.5, tau_cs_MPa: 50}
# fast profile at rate x2 (50 wave transits to the estimated peak): the Brazilian sigma_t is rate-sensitive
# (table 3, fast, seed 1: +0.9 / +1.8 / +3.4% at rate x1/2 / x1 / x2 against rate -> 0), but the +1.6%
# that x2 adds is a fifth of the fast seed scatter (sd 7.6% over seeds 1-3), which a one-seed K_B cell
# carries anyway (its five sigma_cn runs share one packing); 0.56x the CPU (docs/benchmarks.md section 7).
# Smoke and paper keep the default rate (and the smoke campaign its keys)
numerics: {fast: {rate_factor: 2}}
blocks:
  - geometries: {rmin_mm: [0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4], ratio: [1, 2, 3, 4, 5, 6, 7, 8]}
    axes: {sigma_cn_MPa: [1, 5, 15, 20, 30]}
