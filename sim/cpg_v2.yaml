version: 1
seed: 0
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
  fitness_axis: x
  flip_up_z: 0.2
  invalid_fitness: -100.0
  motors: v2
  servo_gain: 40.0
  mass_factor: 1.0
  initial_yaw_deg: 0.0
controller:
  kind: cpg
  arrangement: tripod-ring-1x6
  tau_s: 0.04
  time: continuous
  initial_state_noise: 0.1
  mu: 0.5
  s: 1.0
  i1: -0.3
  i2: 0.3
  coupling: -0.1
  swing_gain: -1.0
  lift_gain: 1.0
  initial_state:
    cpg1: [0.5, -0.5, 0.5, -0.5, 0.5, -0.5]
provenance:
  note: 'v2: the CPG of cpg_v1.yaml in continuous time on the v2 motors (hard 6 rad/s limit). hand-built reaction-diffusion CPG of REFERENCE.md section 5 (Arena/Fortuna 2004): mu=0.5, s=1,
    i1=-0.3, i2=0.3, ring coupling -0.1, tau 0.04 s; layer 1 starts in the tripod pattern (+-0.5) plus
    seeded noise'
