# Plan C (section 2.2): UCS of the table-3 model (Rmin 0.2 mm, ratio 1.67), sigma_cn and tau_cs each
# from 5, 10, 20, 30, 50, 70 MPa -> 30 runs.  Feeds table 7 (fc = a*sigma_cn + b*tau_cs per strength-ratio bin).
plan: C
title: "UCS over sigma_cn x tau_cs: table 7"
test: ucs
count: 30   # runs this file expands to (paper.count is the paper's)
paper:
  text: "UCS, sigma_cn, tau_cs 5, 10, 20, 30, 50, 70 MPa; 30 runs"
  count: 30
  feeds: [table07]
fixed: {rmin_mm: 0.2, ratio: 1.67, kk: 3.5}
blocks:
  # The 6 x 6 grid has 36 pairs; 30 were run.  We keep the 31 pairs whose tau_cs/sigma_cn falls in one of
  # table 7's bins (0.25-0.428, 0.5-0.714, 1, 1.4-2, 2.33-5, 6-14) and drop (70, 70), one of the six
  # ratio-1 pairs, which only fix a + b.  Dropped below the bins (ratio < 0.25): (30,5) (50,5) (50,10)
  # (70,5) (70,10).  Listed as [sigma_cn_MPa, tau_cs_MPa].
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
