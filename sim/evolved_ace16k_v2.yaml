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
    A: [[-0.2804261470147795, 0.28302717901120666, -0.23803692141382493], [-0.484849794907086, 0.5836001592911788,
        -0.9665543567292458], [-0.012856880113207625, 0.943196826893776, -0.4290695424288431]]
    B: [[0.4964359181532243, -0.11442221985900991, -0.5814379147644291], [0.810005141636259, -0.966345430639574,
        -0.22629804307974188], [0.998051764647875, -0.47570640762002103, 0.6980890437185441]]
    z: 0.21136629731140855
  cnn2:
    A: [[-0.5606968914731614, -0.43095710337285653, 0.20689873227932898], [0.22825317060224304, 0.3459636362127705,
        -0.056540983228202], [0.4288980091673871, -0.341526720889225, 0.2629363600612613]]
    B: [[-0.07054611221129403, 0.9378101214206145, -0.6702296541277566], [-0.0765923496678782, -0.029562802855207515,
        0.9603720226461132], [0.6363270320941203, 0.0775607630927313, -0.2027940196465221]]
    z: 0.9445872176268588
  time: continuous
chip:
  name: ace16k
  compile:
    boundary: zero-flux
provenance:
  produced_by: cnnum evolve sim/experiments/ace16k_v2.yaml -o runs/ace16k_v2 --workers N
  experiment: ace16k-two-stage-v2
  optimizer: ga
  stage: 1
  evolve: cnn2
  generation: 9
  fitness: 12.711188495685315
  evaluations: 519
  chip: ace16k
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
  log: sim/evolved_ace16k_v2_log.csv
  plot: sim/evolved_ace16k_v2_fitness.png
