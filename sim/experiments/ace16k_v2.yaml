# Chip-in-the-loop evolution on ace16k: the experiment of paper_v2.yaml with every
# candidate compiled for ace16k and run as its CNN-UM program on the chip model (a fresh
# chip instance per walk), with shorter stages (CNN1 for 15 generations, then CNN2 for 10: ~520 evaluations).
# Run: cnnum evolve sim/experiments/ace16k_v2.yaml -o runs/ace16k_v2
version: 1
name: ace16k-two-stage-v2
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
chip:
  name: ace16k
  compile: {boundary: zero-flux}   # ace16k has no periodic wiring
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
    - {evolve: cnn1, generations: 15}
    - {evolve: cnn2, generations: 10}
  ga: {population: 30, elite: 10, children: 10, random: 10, crossover_points: 3,
       mutation_rate: 0.03, gene_low: -1.0, gene_high: 1.0}
  cma: {sigma0: 0.3, popsize: 20}
