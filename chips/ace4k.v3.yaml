# ACE4k / CNNUC3-class analog CNN-UM chip. Figures from shared REFERENCE.md section 3
# ("s3"); the rest are documented assumptions, meant to be swept.
# v2 (Dec 2026): continuous time. Every transient and network run is integrated at
# analog.substep whatever dt a program writes (v1 stepped networks at the program's dt, so
# closed-loop results measured the compiler's step, not the chip).
# v3 (Dec 2026): the emulation's own float32 rounding is no longer counted as the chip's:
# transients integrate x + dt/tau (-x + A*y + g) as written (analog.integrator: unfolded),
# where v1-v2 folded dt/tau into float32 coefficients, so a cell whose derivative is
# exactly 0 drifted (FIGREC recalled a second object with every non-ideality off).
# Network runs (closed-loop controllers) are unchanged: they run in float64.
profile: ace4k
version: 3
backend: analog
description: ACE4k / CNNUC3-class analog-VLSI CNN-UM, 64x64 cells, 0.5 um
resources:
  array: [64, 64]             # s3
  lams: 4                     # assumption: not in s3
  llms: 4                     # assumption: not in s3
  template_slots: 32          # assumption: not in s3
  radius: 1                   # s3: 3x3 convolution
  boundaries: [fixed, zero-flux]  # assumption: no wrap-around wiring on a planar analog array
  coef_range: [-8, 8]         # assumption: wide enough for the library's largest weight
timing:
  tau_s: 4.0e-8               # assumption: s3 gives ~200 ns per convolution, taken as 5 tau
  template_load_s: 2.0e-6     # assumption: not in s3
  logic_op_s: 2.0e-7          # assumption: as ACE16k (s3)
  io_bytes_per_s: 3.0e+7       # assumption: not in s3
  io_bits: 8                  # assumption: 8-bit pictures
analog:
  integrator: unfolded        # v3: see the header
  substep: 0.05               # assumption (v1): Euler sub-step of picture transients in tau; their
                              # settled outputs do not depend on it
  network_substep: 0.005      # derived (measured): the closed-loop outputs it gives differ from a
                              # 16x finer step by at most 1 LSB of the 8-bit ADC, below the chip's
                              # own noise (4-7 LSB); see chips/README.md "Time semantics"
  time: continuous            # definition: an analog array has no step
  precision: float32
  coef_bits: 7                # s3: better than 7-bit equivalent accuracy
  on_coef_overflow: error
  weight_mismatch: 0.03       # assumption: consistent with 7-bit equivalent accuracy (s3)
  bias_offset: 0.01           # assumption: not found (s3)
  tau_spread: 0.05            # assumption: not found
  gain_gradient: 0.0          # assumption
  noise: 0.005                # assumption: not found (s3); per sqrt(tau)
  dac_bits: 7                 # s3: 7-bit equivalent accuracy
  adc_bits: 7                 # s3: 7-bit equivalent accuracy
  lam_write_error: 0.008      # assumption: 7-bit equivalent (1/128)
  lam_decay_per_s: 10.0       # assumption: not found (s3)
