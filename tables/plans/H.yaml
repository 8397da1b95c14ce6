# Plan H (section 2.2): direct shear of the table-3 model, mu 0.1, 1, 1.7, 3, 5, 7, 10 -> the paper says 24.
# Feeds table 13 (eq. 26: tan(phi) = b_s*(1 - c_s/(mu + d_s)); phi from Mohr-Coulomb), figure 15.
plan: H
title: "Direct shear over mu: b_s c_s d_s (table 13)"
test: shear
count: 21   # runs this file expands to (paper.count is the paper's)
paper:
  text: "direct shear, model Rmin 0.2 mm ratio 1.67, mu 0.1, 1, 1.7, 3, 5, 7, 10; 24 runs"
  count: 24
  feeds: [table13]
fixed: {rmin_mm: 0.2, ratio: 1.67, kk: 3.5}
# 7 listed mu x 3 normal stresses = 21, three fewer than 24, which no choice of normal-stress count
# reaches with 7 mu values.  H + I = 21 + 27 = 48 = the paper's 24 + 24.
# Normal stresses 2, 6, 10 MPa (the paper names none): tan(phi) is the slope of tau over sigma_n, and
# against a cohesion of ~15 MPa a 1-3 MPa span left eq. 26's three parameters unidentifiable at 0.1%
# noise (synthetic test); 10 MPa stays near a third of this model's UCS (~29 MPa).
# (Table 13 reports three other geometries; the text names this one, which we follow.)
blocks:
  - axes: {mu: [0.1, 1, 1.7, 3, 5, 7, 10], normal_stress_MPa: [2, 6, 10]}
