# Plan D (section 2.2): UCS on 36 geometries, kk 1.5-11, strength ratio tau_cs/sigma_cn 0.5, 1, 2 -> 392.
# Feeds table 8 (a_U b_U eq. 12; c_U d_U eq. 13), table 10 (e_U f_U g_U, eq. 16), table 11 (h_U, eq. 19).
plan: D
title: "UCS over kk and strength ratio: tables 8, 10, 11"
test: ucs
count: 392   # runs this file expands to (paper.count is the paper's)
paper:
  text: "36 geometries, UCS, kn/ks 1.5-11, tau_cs/sigma_cn 0.5, 1 and 2; 392 runs"
  count: 392
  feeds: [table08, table10, table11]
fixed: {sigma_cn_MPa: 20}
# kk list (the text gives only 1.5-11): 8 values, denser at low kk where 1/(kk-1) and 1/(kk+g) move most,
# including table 3's 3.5.  392 = 8 kk x 49 (geometry, strength ratio) pairs:
#   ratio 1 on all 36 geometries (table 11's 6 x 6 grid, Rmin 0.1-0.5 mm x ratio 1.2-5),
#   ratio 0.5 on table 8's six eq.-13 rows at 0.5, ratio 2 on table 8's seven eq.-12 rows.
blocks:
  - geometries: {rmin_mm: [0.1, 0.15, 0.2, 0.3, 0.4, 0.5], ratio: [1.2, 1.67, 2, 3, 4, 5]}
    fixed: {strength_ratio: 1}
    axes: {kk: [1.5, 2, 3, 3.5, 5, 7, 9, 11]}
  - geometries: [[0.2, 1.67], [0.15, 2], [0.3, 2], [0.1, 3], [0.15, 4], [0.15, 5]]
    fixed: {strength_ratio: 0.5}
    axes: {kk: [1.5, 2, 3, 3.5, 5, 7, 9, 11]}
  - geometries: [[0.2, 1.67], [0.15, 2], [0.3, 2], [0.1, 3], [0.15, 3], [0.2, 3], [0.3, 3]]
    fixed: {strength_ratio: 2}
    axes: {kk: [1.5, 2, 3, 3.5, 5, 7, 9, 11]}
