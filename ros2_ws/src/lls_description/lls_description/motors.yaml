# Actuators of one leg of the LLS runner (paper V-A, Fig. 10) and the drive board (V-D).
# Read by lls_description.motors.load_motors().  SI units: N m, A, V, ohm,
# kg m^2 (1 g cm^2 = 1e-7 kg m^2), kg; speeds in rpm where the key says so.
#
# Choice: maxon RE 25 (25 mm, graphite brushes, 20 W, 24 V winding, order
# number 118752) for both actuators;
#  - crank: planetary gearhead GP 32 C (32 mm, ceramic, 2 stages, 23:1, order
#    number 166936): ~0.1-0.3 N m at ~200-400 rpm at the crank (docs/mujoco_model.md,
#    Fig. 10); 23:1 keeps the motor under the gearhead's 8000 rpm input limit.
#  - hip: a ONE-stage GP 32 C (3.7:1).  The hip's reflected rotor inertia
#    J N (N - 1) must stay below ~6e-5 kg m^2 or the swing leg's reaction on the
#    body destabilises the gait (docs/mujoco_model.md); with 23:1 it would be
#    5.9e-4 kg m^2.  The hip torques needed by the 10 g legs are small (< 0.1 N m).
#
# Sources (no live web access from this machine; the numbers were taken from
# stored public copies and cross-checked against each other and against the
# motor equations, e.g. stall current = 24 V / 2.32 ohm = 10.3 A, stall torque =
# 23.4 mN m/A * 10.4 A = 243 mN m, no-load speed ~ 408 rpm/V * 24 V):
#  - maxon product page RE 25 118752, https://www.maxongroup.com/maxon/view/product/motor/dcmotor/re/re25/118752
#    as transcribed in two independent public repositories (a Copley/maxon constants
#    library and a tendon-hand model README quoting the May 2017 catalogue page).
#  - maxon product page GP 32 C 166936, https://www.maxongroup.com/maxon/view/product/gear/planetary/gp32/166936
#    as transcribed in the same constants library.
# NOT verified against the live datasheet: every number below is a transcription;
# the masses (130 g, 160 g) are from the same transcription and were not checked
# against a catalogue PDF.  The gearhead's efficiency (75 %) is the datasheet's
# *max.* efficiency; it is applied as a constant.
drive:
  voltage: 40.0      # paper V-D: boards for two 40 V, 12 A brushed DC motors
  current: 12.0
crank:
  motor:
    name: "maxon RE 25, graphite brushes, 20 W, 24 V"
    part_number: "118752"
    nominal_voltage: 24.0
    no_load_speed_rpm: 9560.0
    no_load_current: 0.0369
    nominal_speed_rpm: 8330.0
    nominal_torque: 0.0263          # max. continuous torque 26.3 mN m
    nominal_current: 1.16           # max. continuous current
    stall_torque: 0.243
    stall_current: 10.4
    terminal_resistance: 2.32
    torque_constant: 0.0234         # 23.4 mN m / A
    speed_constant_rpm_per_v: 408.0
    rotor_inertia: 1.08e-6          # 10.8 g cm^2
    max_speed_rpm: 14000.0          # max. permissible speed
    mass: 0.130
  gearhead:
    name: "maxon GP 32 C, 32 mm, ceramic, 2-stage, 23:1"
    part_number: "166936"
    ratio: 23.04                    # absolute reduction 576/25
    efficiency: 0.75                # max. efficiency
    max_continuous_torque: 3.0
    max_intermittent_torque: 3.75
    max_input_speed_rpm: 8000.0
    inertia: 0.8e-7                 # 0.8 g cm^2 referred to the input
    mass: 0.160
hip:
  motor:
    name: "maxon RE 25, graphite brushes, 20 W, 24 V"
    part_number: "118752"
    nominal_voltage: 24.0
    no_load_speed_rpm: 9560.0
    no_load_current: 0.0369
    nominal_speed_rpm: 8330.0
    nominal_torque: 0.0263
    nominal_current: 1.16
    stall_torque: 0.243
    stall_current: 10.4
    terminal_resistance: 2.32
    torque_constant: 0.0234
    speed_constant_rpm_per_v: 408.0
    rotor_inertia: 1.08e-6
    max_speed_rpm: 14000.0
    mass: 0.130
  gearhead:
    # One-stage GP 32 C.  UNVERIFIED: only the 2-stage 23:1 (166936) datasheet was found;
    # the 1-stage ratio (3.7:1 nominal, the usual maxon one-stage reduction), its efficiency
    # (80 %), torques (1.0 Nm continuous = the low end of the "1.0 - 6.0 Nm" GP 32 C range,
    # 1.25 Nm intermittent), inertia and mass below are our best estimates, not
    # datasheet transcriptions.  Order number left open for that reason.
    name: "maxon GP 32 C, 32 mm, ceramic, 1-stage, 3.7:1 (values unverified)"
    part_number: "unverified (GP 32 C one-stage)"
    ratio: 3.7
    efficiency: 0.80
    max_continuous_torque: 1.0
    max_intermittent_torque: 1.25
    max_input_speed_rpm: 8000.0
    inertia: 1.5e-7
    mass: 0.118
