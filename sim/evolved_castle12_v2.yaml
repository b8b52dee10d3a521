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
    A: [[-0.6053022704464726, -0.7918339296439301, 0.5067308362567169], [-0.3242915944414899, 0.15562329397718844,
        0.1472866641317696], [-0.7368129005006196, 0.4321079893927866, 0.11307896685122243]]
    B: [[-0.7990554204986273, 0.8536104047171724, 0.24462672743052027], [-0.7665802864379956, -0.7736516799071553,
        0.8310728078294349], [-0.8158220686217676, -0.15456618610912543, -0.3749659683757727]]
    z: 0.5281137982441064
  cnn2:
    A: [[0.7003569292793279, -0.113597210030153, 0.15333585626263013], [0.15733245073806557, -0.03702181173439967,
        -0.42369564776851987], [0.4823229949976673, 0.41500590226047174, -0.036212974112787455]]
    B: [[-0.7729288939492416, 0.4849468565238422, 0.77671880605817], [0.20699264325713296, -0.23548270873687582,
        0.30493825890885273], [0.07485370570646932, 0.9729403844347599, 0.971641722730265]]
    z: 0.46317605304019716
  time: continuous
chip:
  name: castle12
provenance:
  produced_by: cnnum evolve sim/experiments/castle12_v2.yaml -o runs/castle12_v2 --workers N
  experiment: castle12-two-stage-v2
  optimizer: ga
  stage: 1
  evolve: cnn2
  generation: 9
  fitness: 17.739453826131694
  evaluations: 519
  chip: castle12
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
  log: sim/evolved_castle12_v2_log.csv
  plot: sim/evolved_castle12_v2_fitness.png
