# The ideal chip: exact template values, float64 arithmetic, any array size, no costs.
# Time (v1): network runs (LOADN/NRUN) are forward Euler at the program's dt; superseded by
# ideal.v2.yaml (RK4), kept so old results reproduce.
profile: ideal
version: 1
backend: ideal
description: Ideal CNN model, exact coefficients in float64; any array size, zero chip time
resources:
  array: null                               # definition: an ideal chip has any size
  lams: 64                                  # assumption: generous, so programs never run out
  llms: 64                                  # assumption: as lams
  template_slots: 64                        # assumption: as lams
  radius: 2                                 # the core supports r = 1 and r = 2 (issue 2)
  boundaries: [fixed, zero-flux, periodic]  # every boundary of the core (REFERENCE.md s1)
  coef_range: null                          # definition: unlimited
timing:
  tau_s: 0.0                                # definition: the ideal model costs no time
ideal:
  dtype: float64                            # issue 2: float64 by default
