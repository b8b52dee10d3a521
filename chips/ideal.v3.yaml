# The ideal chip: exact template values, float64 arithmetic, any array size.
# v3 (Dec 2026): as v2 (RK4 networks, unchanged picture transients), plus a nominal timing
# model: every integration step of every cell costs cell_step_s, the cost of computing it
# digitally, so chip time (and a chip-time budget such as `cnnum exec --max-chip-time`)
# bounds the ideal model's work as it does castle12's. Results other than chip time are
# those of v2; ideal@2 keeps zero chip time for old reports.
profile: ideal
version: 3
backend: ideal
description: Ideal CNN model, exact coefficients in float64; any array size, nominal chip time per cell-step
resources:
  array: null                               # definition: an ideal chip has any size
  lams: 64                                  # assumption: generous, so programs never run out
  llms: 64                                  # assumption: as lams
  template_slots: 64                        # assumption: as lams
  radius: 2                                 # definition: the core supports r = 1 and r = 2
  boundaries: [fixed, zero-flux, periodic]  # every boundary of the core (REFERENCE.md s1)
  coef_range: null                          # definition: unlimited
timing:
  tau_s: 0.0                                # definition: the ideal model has no time constant
  cell_step_s: 1.0e-9                       # assumption: nominal, castle12's 1 ns per cell-iteration
ideal:
  dtype: float64                            # definition: float64 by default
  network_method: rk4                       # definition: the continuous-time reference
