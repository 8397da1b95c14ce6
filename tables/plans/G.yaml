# Plan G (section 2.2): direct shear of the table-3 model, sigma_cn and tau_cs from 5-70 MPa -> 90 runs.
# Feeds table 12 (c = sigma_cn*(a + b*tau_cs/sigma_cn) per strength-ratio bin; c from Mohr-Coulomb).
plan: G
title: "Direct shear over sigma_cn x tau_cs: cohesion, table 12"
test: shear
count: 90   # runs this file expands to (paper.count is the paper's)
paper:
  text: "direct shear, sigma_cn, tau_cs 5, 10, 20, 30, 50, 70 MPa; 90 runs"
  count: 90
  feeds: [table12]
fixed: {rmin_mm: 0.2, ratio: 1.67, kk: 3.5}
# 90 = plan C's 30 (sigma_cn, tau_cs) pairs x 3 normal stresses; the paper names no normal stress.
# 1, 2, 3 MPa stay below half the weakest pair's UCS (about 7 MPa at 5/5 MPa), so the box shears the
# bonds rather than crushing the specimen, and three points give c and phi with a residual.
blocks:
  - cases:
      names: [sigma_cn_MPa, tau_cs_MPa]
      values:
        - [5, 5]
        - [5, 10]
        - [5, 20]
        - [5, 30]
        - [5, 50]
        - [5, 70]
        - [10, 5]
        - [10, 10]
        - [10, 20]
        - [10, 30]
        - [10, 50]
        - [10, 70]
        - [20, 5]
        - [20, 10]
        - [20, 20]
        - [20, 30]
        - [20, 50]
        - [20, 70]
        - [30, 10]
        - [30, 20]
        - [30, 30]
        - [30, 50]
        - [30, 70]
        - [50, 20]
        - [50, 30]
        - [50, 50]
        - [50, 70]
        - [70, 20]
        - [70, 30]
        - [70, 50]
    axes: {normal_stress_MPa: [1, 2, 3]}
