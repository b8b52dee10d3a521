# How much static mismatch can the library templates take on an ACE16k-style chip?
sweep: ace16k-mismatch
version: 1
description: error rate of some library templates against the per-cell weight mismatch
workload:
  kind: templates
  templates: [EDGE, HOLE, FIGREC, CCD, SHADOW, CONNECTI, LOGAND]
  pictures: {count: 2, shape: [32, 32], seed: 1}
chip: ace16k@1                 # the profile the recorded answer was measured on
set:
  analog.noise: 0.0
grid:
  analog.weight_mismatch: [0.0, 0.01, 0.02, 0.05, 0.1, 0.2]
seeds: 4

# Answer (2026-12-14, `cnnum sweep ace16k-mismatch -o OUT --workers 1`, cnnum 0.1.0): error
# rate, mean over 4 instances, at mismatch 0.05 / 0.1 / 0.2: EDGE 0.0055 / 0.066 / 0.15,
# HOLE 0 / 0.016 / 0.015, CONNECTI 0.00037 / 0.0048 / 0.014, SHADOW 0 / 0.0038 / 0.17,
# CCD 0 / 0 / 0.21, LOGAND 0 / 0 / 0.0028, FIGREC 0.0029 / 0.0029 / 0.0034 (its
# zero-margin cells, see fragile-templates.yaml). Everything is exact up to 2%.
