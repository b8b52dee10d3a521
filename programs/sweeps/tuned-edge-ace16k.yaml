# Question: does robust tuning (cnnum tune, REFERENCE.md section 3) recover EDGE's
# robustness to static weight mismatch on an ACE16k-style chip? EDGE (the library's) and
# EDGE_ACE16K (programs/templates/tuned/edge_ace16k.yaml, tuned at weight_mismatch 0.1 on
# chip instances 1000..1007 and 24x24 pictures of seed 0) on held-out chip instances
# (seeds 0..3) and held-out pictures (32x32, seed 1), against the mismatch.
sweep: tuned-edge-ace16k
version: 1
description: error rate of EDGE and the robust-tuned EDGE_ACE16K against weight mismatch on ace16k
workload:
  kind: templates
  templates: [EDGE, EDGE_ACE16K]
  library: tuned/edge_ace16k.yaml
  pictures: {count: 2, shape: [32, 32], seed: 1}
chip: ace16k@1                 # the profile the recorded answer was measured on
grid:
  analog.weight_mismatch: [0.0, 0.02, 0.05, 0.1, 0.15, 0.2]
seeds: 4

# Answer (2026-12-14, `cnnum sweep tuned-edge-ace16k -o OUT --workers 1`, cnnum 0.1.0):
# yes, about half of the errors come back where it was tuned and beyond. Error rate, mean
# +- sd over the 4 held-out instances, EDGE -> EDGE_ACE16K: mismatch 0: 0 -> 0;
# 0.02: 0 -> 0.00012; 0.05: 0.0055 -> 0.0063; 0.1: 0.066 -> 0.031; 0.15: 0.117 -> 0.058;
# 0.2: 0.152 -> 0.094. The price: a slightly worse template at low mismatch (it trades
# margin near 2-5% for margin at 10-20%); tune at the chip's measured mismatch.
