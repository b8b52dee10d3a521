# ACE16k analog CNN-UM chip (Rodriguez-Vazquez et al., TCAS-I 2004). Figures from shared
# REFERENCE.md section 3 ("s3"). Per-cell offset, noise and memory leakage figures were NOT
# found (s3): those values are documented assumptions, meant to be swept.
# v2 (Dec 2026): continuous time. Every transient and network run is integrated at
# analog.substep whatever dt a program writes (v1 stepped networks at the program's dt, so
# closed-loop results measured the compiler's step, not the chip).
# v3 (Dec 2026): the emulation's own float32 rounding is no longer counted as the chip's:
# transients integrate x + dt/tau (-x + A*y + g) as written (analog.integrator: unfolded),
# where v1-v2 folded dt/tau into float32 coefficients, so a cell whose derivative is
# exactly 0 drifted (FIGREC recalled a second object with every non-ideality off).
# Network runs (closed-loop controllers) are unchanged: they run in float64.
profile: ace16k
version: 3
backend: analog
description: ACE16k analog-VLSI CNN-UM, 128x128 cells, 0.35 um (2004)
resources:
  array: [128, 128]           # s3
  lams: 8                     # s3: up to 8 grayscale images stored in the array
  llms: 2                     # assumption: binary memory count not in s3
  template_slots: 32          # assumption: s3 gives 32 kb instruction memory, not a slot count
  radius: 1                   # s3: 3x3 convolution
  boundaries: [fixed, zero-flux]  # assumption: no wrap-around wiring on a planar analog array
  coef_range: [-8, 8]         # assumption: wide enough for the library's largest weight (EDGE's 8)
timing:
  tau_s: 2.0e-8               # assumption: transients settle in about 100 ns (s3), taken as 5 tau
  template_load_s: 1.0e-6     # assumption: s3 gives < 1.5 us for a whole 3x3 convolution
  logic_op_s: 2.0e-7          # s3: Boolean image operation < 200 ns
  io_bytes_per_s: 1.2e+8       # s3: 120 MB/s over a 32-bit bus
  io_bits: 8                  # s3: 8-bit image I/O
analog:
  integrator: unfolded        # v3: see the header
  substep: 0.05               # assumption (v1): Euler sub-step of picture transients in tau; their
                              # settled outputs do not depend on it
  network_substep: 0.005      # derived (measured): the closed-loop outputs it gives differ from a
                              # 16x finer step by at most 1 LSB of the 8-bit ADC, below the chip's
                              # own noise (4-7 LSB); see chips/README.md "Time semantics"
  time: continuous            # definition: an analog array has no step
  precision: float32          # assumption: far finer than the chip's ~8-bit accuracy
  coef_bits: 8                # assumption: s3 says weights come from a discrete set of values
  on_coef_overflow: error
  weight_mismatch: 0.05       # s3: weights realised to about 5-10% of nominal (lower end: calibrated)
  bias_offset: 0.01           # assumption: not found (s3)
  tau_spread: 0.05            # assumption: not found
  gain_gradient: 0.0          # assumption: no systematic gradient unless set
  noise: 0.005                # assumption: not found (s3); per sqrt(tau)
  dac_bits: 8                 # s3: 8-bit image I/O
  adc_bits: 8                 # s3: 8-bit image I/O
  lam_write_error: 0.005      # assumption: not found (s3)
  lam_decay_per_s: 10.0       # assumption: not found (s3); about 1% per ms of storage
