# The paper's two-stage experiment (Bilotta et al. 2008, section 5) again, made true to
# chips (v2): motors with a hard 6 rad/s limit (simulation.motors: v2), the controller in
# continuous time (each chip integrates it: the ideal model at its converged step,
# castle12 at its h, an analog chip continuously), and a robust fitness: the mean
# distance over 3 walks drawn from a seeded distribution (episode seed, friction +-20 %,
# mass +-10 %, heading +-10 deg). A walk that flips ranks below every valid one
# (invalid_fitness -100 m). GA with population 30 (elite 10 + 10 children by 3-point
# crossover and 3% mutation + 10 random). The stages run in the other order the paper's
# text reports (CNN1 for 40 generations, then CNN2 for 20: ~1,220 evaluations of 3 walks):
# in continuous time a random CNN1 settles to a fixed point, so evolving CNN2 first (the
# v1 order) found nothing to follow (best 0.13 m after 11 generations, measured). Run: cnnum evolve sim/experiments/paper_v2.yaml -o runs/paper_v2
version: 1
name: paper-two-stage-v2
seed: 1                        # evaluation seed (initial CNN states) and GA seed
simulation:
  robot: hexapod_v1
  physics_hz: 240.0
  solver_iterations: 20
  gravity: -9.81
  deterministic_overlapping_pairs: true
  ground_friction: 1.0
  foot_friction: 1.0
  restitution: 0.0
  spawn_height: 0.16
  settle_s: 0.5
  seconds: 20.0
  control_every: 4             # 60 Hz control
  motor_force: 1.5
  motor_max_velocity: 6.0
  position_gain: 0.3
  velocity_gain: 1.0
  fitness_axis: x
  flip_up_z: 0.2
  invalid_fitness: -100.0        # below any distance a 20 s walk can reach
  motors: v2                   # velocity servo, hard speed limit (sim/README.md)
  servo_gain: 40.0
controller:
  kind: cnn
  arrangement: torus-2x3       # rows = left/right, columns = front/middle/back (figure 14)
  model: cy
  tau_s: 0.05                  # the CNN's time constant in seconds
  time: continuous             # an ODE: each chip integrates it its own way
  initial_state_noise: 0.1
  # The paper does not give the CNN1 used while CNN2 evolves first: this is a random
  # genome (numpy default_rng(1).uniform(-1, 1, 19)), kept fixed. CNN2 here is only a
  # starting point (it is evolved in stage 1): each elevation follows its CNN1 cell.
  cnn1:
    A: [[0.0236, 0.9009, -0.7117], [0.8973, -0.3763, -0.1533], [0.6554, -0.1816, 0.0992]]
    B: [[-0.9449, 0.507, 0.0763], [-0.3405, 0.5769, -0.3936], [-0.093, -0.7319, -0.1938]]
    z: -0.5931
  cnn2:
    A: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]
    B: [[0, 0, 0], [0, 1, 0], [0, 0, 0]]
    z: 0.0
evaluation:
  count: 3
  aggregate: mean
  episode_seeds: true
  friction: [0.8, 1.2]
  mass: [0.9, 1.1]
  yaw_deg: [-10, 10]
  chip_instances: true
evolution:
  optimizer: ga
  stages:
    - {evolve: cnn1, generations: 40}
    - {evolve: cnn2, generations: 20}
  ga: {population: 30, elite: 10, children: 10, random: 10, crossover_points: 3,
       mutation_rate: 0.03, gene_low: -1.0, gene_high: 1.0}
  cma: {sigma0: 0.3, popsize: 20}
