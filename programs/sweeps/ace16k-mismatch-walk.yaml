# Question: how much static weight mismatch can the evolved controller (sim/evolved_v1.yaml)
# take on an ACE16k-style analog chip before it stops walking (the grid of issue 6, 0..0.1,
# extended to 0.5 to find where it breaks)? Each seed is one chip
# instance (its mismatch frozen per seed); the other analog defaults of ace16k v1 stay on
# (8-bit coefficients and I/O, noise 0.005, bias offset 0.01, tau spread 0.05).
# The controller's CNNs live on a 2x3 torus; ace16k v1 has no wrap-around wiring, so this
# sweep ASSUMES the torus is wired (resources.boundaries adds 'periodic'). The compiler's
# torus embedding (issue 6, Compile) is meant to replace this assumption.
sweep: ace16k-mismatch-walk
version: 1
description: distance walked by the evolved controller against per-cell weight mismatch on ace16k
workload:
  kind: walk
  controller: evolved_v1
  seconds: 20
  brain: network
chip: ace16k@1                 # the profile the recorded answer was measured on
set:
  resources.boundaries: [fixed, zero-flux, periodic]
grid:
  analog.weight_mismatch: [0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5]
seeds: 4

# Answer (2026-12-14, `cnnum sweep ace16k-mismatch-walk -o OUT --workers 1`, brain:
# network, cnnum 0.1.0): up to 10% mismatch costs nothing measurable: distance in 20 s,
# mean +- sd over 4 chip instances: 0: 10.28+-0.79 m, 0.01: 10.51+-0.73, 0.02: 10.26+-0.9,
# 0.05: 9.90+-0.78, 0.1: 10.25+-0.67; it degrades at 0.2 (8.87+-1.7, worst instance
# 6.14 m) and breaks at 0.3 (2.64+-6.7: two of four instances walk backwards, -5.03 and
# -1.45 m) and 0.5 (4.53+-4.7, two instances stand still). So: ~20% mismatch, with 10% safe.
# For scale: the ideal chip walks 14.66 m, ace16k with mismatch, noise, offsets and tau
# spread all zero 11.99 m (the 8-bit coefficient/I-O grid and the FSR model); the other
# ace16k defaults (noise 0.005, bias offset 0.01, tau spread 0.05) cost another ~1.7 m.
