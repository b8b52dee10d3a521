version: 1
seed: 1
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
  control_every: 4
  motor_force: 1.5
  motor_max_velocity: 6.0
  position_gain: 0.3
  velocity_gain: 1.0
  motors: v2
  servo_gain: 40.0
  mass_factor: 1.0
  initial_yaw_deg: 0.0
  fitness_axis: x
  flip_up_z: 0.2
  invalid_fitness: -100.0
controller:
  kind: cnn
  arrangement: torus-2x3
  tau_s: 0.05
  initial_state_noise: 0.1
  model: cy
  cnn1:
    A: [[-0.6053022704464726, 0.11889635875547211, -0.21254957326452906], [-0.0940070613399735, 0.11196207620173304,
        0.1472866641317696], [-0.34819556936832274, 0.4321079893927866, 0.9934895102459678]]
    B: [[-0.237986729507903, -0.7346074049064255, 0.5505752287350834], [-0.5580616724702661, -0.666833646948362,
        0.8310728078294349], [-0.31021128976131807, -0.7384137584102906, 0.9299354879594715]]
    z: 0.9579412213112781
  cnn2:
    A: [[0.47725028242724443, 0.0, 0.4030805362700829], [-0.324164976508615, 0.1903541798784949, -0.7855298655905829],
      [0.0, 0.0, 0.0]]
    B: [[0.0, 0.0, 0.0], [0.0, 0.17336747319451895, 0.9452026749640945], [-0.7559922944178363, 0.2668481826743676,
        0.9876095755879795]]
    z: 0.14237253096486024
  time: continuous
provenance:
  produced_by: cnnum evolve sim/experiments/paper_v2.yaml -o runs/paper_v2 --workers N
  experiment: paper-two-stage-v2
  optimizer: ga
  stage: 1
  evolve: cnn2
  generation: 12
  fitness: 17.230998158251865
  evaluations: 1219
  chip: ideal
  evaluation:
    count: 3
    aggregate: mean
    quantile: 0.25
    episode_seeds: true
    friction: [0.8, 1.2]
    mass: [0.9, 1.1]
    yaw_deg: [-10.0, 10.0]
    chip_instances: true
  versions:
    cnnum: 0.1.0
    pybullet_api: 202010061
    numpy: 2.4.6
    numba: 0.68.1
    pybullet: 3.2.7
    cma: 4.6.0
  git_revision: e125f9c+dirty
  log: sim/evolved_ideal_v2_log.csv
  plot: sim/evolved_ideal_v2_fitness.png
