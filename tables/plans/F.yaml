# Plan F (section 2.2): UCS on 8 geometries, E_c 1, 5, 10, 15, 20 GPa -> 40 runs.
# Feeds table 9's K_E (eq. 16: E = E_c * RR * K_E, a line through the origin per geometry), figures 12(b), 13.
plan: F
title: "UCS over E_c: K_E (table 9)"
test: ucs
count: 40   # runs this file expands to (paper.count is the paper's)
paper:
  text: "8 geometries, UCS, E_c 1, 5, 10, 15, 20 (GPa); 40 runs"
  count: 40
  feeds: [table09]
fixed: {kk: 3.5}
blocks:
  # Table 9's eight geometries, [rmin_mm, ratio].
  - geometries: [[0.1, 1.67], [0.2, 1.67], [0.15, 2], [0.3, 2], [0.1, 3], [0.3, 3], [0.15, 4], [0.2, 4]]
    axes: {E_c_GPa: [1, 5, 10, 15, 20]}
