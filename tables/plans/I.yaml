# Plan I (section 2.2): direct shear of the table-3 model, kk 1.5, 2, 2.5, 3, 3.5, 4, 5, 6, 9 -> paper 24.
# No regression in the paper: c and tan(phi) vs kk ("little influence for 2-6").
plan: I
title: "Direct shear over kk: c and tan(phi) vs kk"
test: shear
count: 27   # runs this file expands to (paper.count is the paper's)
paper:
  text: "direct shear, model Rmin 0.2 mm ratio 1.67, kn/ks 1.5, 2, 2.5, 3, 3.5, 4, 5, 6, 9; 24 runs"
  count: 24
  feeds: ["section 2.3 (5) and (6): c, tan(phi) vs kk"]
fixed: {rmin_mm: 0.2, ratio: 1.67}
# 9 listed kk x 3 normal stresses (plan H's 2, 6, 10 MPa) = 27, three more than 24.  With plan H (21) the
# total is the paper's 48; the kk 3.5 runs are the same specs as H's mu 1.7 runs (run once).
blocks:
  - axes: {kk: [1.5, 2, 2.5, 3, 3.5, 4, 5, 6, 9], normal_stress_MPa: [2, 6, 10]}
