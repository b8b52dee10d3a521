# The ideal chip: exact template values, float64 arithmetic, any array size, no costs.
# v2 (Dec 2026): the continuous-time reference. Network runs (LOADN/NRUN) are integrated
# with RK4 at the program's dt, as the direct controller path does; continuous-time
# controllers get 0.0125 tau (a numerical choice, measured converged: chips/README.md
# "Time semantics"); --dt overrides it. Picture transients are unchanged.
profile: ideal
version: 2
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
  dtype: float64                            # definition: float64 by default
  network_method: rk4                       # definition: the continuous-time reference
