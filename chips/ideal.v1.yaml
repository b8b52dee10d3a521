# The ideal chip: exact template values, float64 arithmetic, any array size, no costs.
# Time: the continuous-time reference. A continuous-time controller's network is integrated
# with RK4 at 0.0125 tau (a numerical choice, measured converged: chips/README.md "Time
# semantics"); --dt overrides it.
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
