# The LLS robot's one description (lls_description): every dimension of the robot is read from this
# file: the host's nodes and the board's CONFIG (lls_description.LegGeometry), the MuJoCo robot, its
# MJCF and URDF (lls_sim.mujoco_model.robot_params.load_design), the rigid-body model.
# SI units, radians; REP-103 body frame (x forward, y left).  The MJCF is generated from this
# file; the rigid-body model reads the same values via RobotDesign.to_lls_params().
# Paper values: total mass 1.5 kg, body inertia 0.00894 kg m^2, hips (+-0.06, -0.04) m,
# l0 = 0.14 m, l_dev = 0.015 m, k = 315 N/m, c = 1 kg/s, envelope 40 x 15 x 20 cm.
# Our choices (docs/mujoco_model.md): 10 g legs, a 50 mm connecting rod, caster friction 0.001,
# damper on the hip-to-foot rate ("total", as the rigid-body model), 0.5 ms physics step.
robot:
  body:
    mass: 1.48
    yaw_inertia: 0.00894
    envelope_lateral: 0.4
    envelope_fore_aft: 0.15
    envelope_height: 0.2
    visual_size:
    - 0.15
    - 0.13
    - 0.06
  leg:
    rest_length: 0.14
    crank_length: 0.015
    rod_length: 0.05
    crank_pivot_offset: 0.02
    stiffness: 315.0
    damping: 1.0
    max_compression: 0.06
    damper_on: total
    housing_mass: 0.005
    housing_com: 0.02
    housing_yaw_inertia: 4.0e-06
    crank_mass: 0.0008
    rod_mass: 0.0006
    slider_mass: 0.0016
    piston_mass: 0.002
  hips:
    lateral: 0.06
    fore_aft: -0.04
  casters:
    friction_coefficient: 0.001
    gravity: 9.81
    regularisation_speed: 0.01
    yaw_radius: 0.05
  numerics:
    physics_dt: 0.0005
    control_dt: 0.001
    constraint_timeconst: 0.002
  # Motor-shaft encoders (lls_description.encoders): counts per turn of one channel, quadrature
  # factor; the board's CONFIG gives it counts per motor turn (their product).
  encoders:
    counts_per_turn: 512
    quadrature: 4
  # Yaw-rate gyro on the body (lls_sim.mujoco_model.sensors.GyroParams): a BMI088-class part
  # after the board's at-rest bias calibration. enabled: false = encoders and switches only.
  gyro:
    enabled: true
    noise_density: 0.00024
    bias: 0.0005
  # The running plane (docs/slopes.md): incline [rad] in [-pi/2, pi/2], heading [rad] of the
  # robot's start from the uphill fall line (0 uphill). lls_sim_run run --incline DEG overrides.
  terrain:
    incline: 0.0
    heading: 0.0
  # The feet's claws (paper V-C, Fig. 12; lls_sim.mujoco_model.robot_params.ClawParams): the largest
  # in-plane force [N] a planted foot holds before it slips (the stance is then lost). Not in the paper:
  # the robot's weight, 1.5 kg x 9.81 m/s^2, until a pull test of the real foot gives it. .inf: never slips.
  claws:
    grip_force: 14.7
# The climbing design (docs/slopes.md): the same robot with a 30 mm crank on a 100 mm rod. Only what
# it changes; lls_description.LegGeometry.of_robot(variant="climbing"), lls_sim's ClimbDesign.
variants:
  climbing:
    leg:
      crank_length: 0.03
      rod_length: 0.1
