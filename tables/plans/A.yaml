# Plan A (section 2.2): direct tension on 56 geometries, 5 normal bond strengths, kk 3.5 -> 280 runs.
# Feeds table 4's K_D (eq. 9: sigma_t = sigma_cn * RR * K_D, a line through the origin per geometry).
plan: A
title: "Direct tension: K_D per geometry (table 4)"
test: tension
count: 280   # runs this file expands to (paper.count is the paper's)
paper:
  text: "56 geometries x 5 direct tension tests, sigma_cn 1, 5, 15, 20, 30 MPa, kn/ks 3.5; 280 runs"
  count: 280
  feeds: [table04]
fixed: {kk: 3.5, tau_cs_MPa: 50}
# fast profile at rate x2 (50 wave transits to the estimated peak): direct tension is rate-insensitive
# within the scatter of the rate itself (table 3, fast, seed 1: sigma_t 9.67 / 9.77 / 9.75 MPa at rate
# x2 / x1 / x1/2, -0.5% / +0.5% / +0.3% against rate -> 0) at 0.48x the CPU (docs/benchmarks.md
# section 7); smoke and paper keep the default rate (and the smoke campaign its keys)
numerics: {fast: {rate_factor: 2}}
blocks:
  # Table 4's K_D grid: Rmin rows 0.1-0.5 mm, 8 ratio columns (the 8th, unlabelled in the PDF, read as 7).
  # It has 6 Rmin rows (48 cells); Rmin 0.25 mm (a row of table 4's K_B) is added to reach 56 = 7 x 8.
  - geometries: {rmin_mm: [0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5], ratio: [1.2, 1.67, 2, 3, 4, 5, 6, 7]}
    axes: {sigma_cn_MPa: [1, 5, 15, 20, 30]}
