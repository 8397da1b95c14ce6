# Plan B (section 2.2): direct tension on 21 geometries x (sigma_cn 1, 5, 15 MPa) x (kk 1, 2, 3.5, 6) -> 252.
# Feeds table 5: a_D, b_D (eq. 9) and c_D, d_D (eq. 10) per geometry.
plan: B
title: "Direct tension over sigma_cn and kk: a_D b_D c_D d_D (table 5)"
test: tension
count: 252   # runs this file expands to (paper.count is the paper's)
paper:
  text: "21 geometries x 12 direct tension tests, sigma_cn 1, 5, 15 MPa, kn/ks 1, 2, 3.5, 6; 252 runs"
  count: 252
  feeds: [table05]
fixed: {tau_cs_MPa: 50}
# fast profile at rate x2 (50 wave transits to the estimated peak): direct tension is rate-insensitive
# within the scatter of the rate itself (table 3, fast, seed 1: sigma_t 9.67 / 9.77 / 9.75 MPa at rate
# x2 / x1 / x1/2, -0.5% / +0.5% / +0.3% against rate -> 0) at 0.48x the CPU (docs/benchmarks.md
# section 7); smoke and paper keep the default rate (and the smoke campaign its keys)
numerics: {fast: {rate_factor: 2}}
blocks:
  # Table 5's grid is Rmin 0.1-0.5 mm x ratio 1.67, 2, 3, 4 (24 cells); 19 cells hold a fit. The 21
  # geometries are those 19 plus the two empty cells with the smallest Rmax, (0.1, 4) and (0.3, 1.67);
  # the empty cells (0.2, 3), (0.4, 4), (0.5, 4) are left out.
  - geometries:
      - [0.1, 1.67]
      - [0.1, 2]
      - [0.1, 3]
      - [0.1, 4]
      - [0.15, 1.67]
      - [0.15, 2]
      - [0.15, 3]
      - [0.15, 4]
      - [0.2, 1.67]
      - [0.2, 2]
      - [0.2, 4]
      - [0.3, 1.67]
      - [0.3, 2]
      - [0.3, 3]
      - [0.3, 4]
      - [0.4, 1.67]
      - [0.4, 2]
      - [0.4, 3]
      - [0.5, 1.67]
      - [0.5, 2]
      - [0.5, 3]
    axes: {sigma_cn_MPa: [1, 5, 15], kk: [1, 2, 3.5, 6]}
