# Plan E (section 2.2): UCS on 3 geometries, mu 0.1, 0.9, 1.7, 2.5, 5 -> the paper says 18 runs.
# No regression in the paper: figure 12(a), fc vs mu.
plan: E
title: "UCS over mu: figure 12(a)"
test: ucs
count: 15   # runs this file expands to (paper.count is the paper's)
paper:
  text: "3 geometries, UCS, mu 0.1, 0.9, 1.7, 2.5, 5; 18 runs"
  count: 18
  feeds: [figure12a]
fixed: {kk: 3.5}
# 3 geometries x the 5 listed mu = 15, three fewer than the paper's 18 (18 is not 3 x 5; we add no mu
# the paper does not list).  The geometries are table 13's three, the paper's other mu study.
blocks:
  - geometries: [[0.15, 1.67], [0.2, 2], [0.3, 3]]
    axes: {mu: [0.1, 0.9, 1.7, 2.5, 5]}
