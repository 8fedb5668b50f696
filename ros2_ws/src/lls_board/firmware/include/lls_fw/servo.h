/* The 1 kHz leg servo of the motor board (paper V-D: the boards "implement the
 * feedback control laws" at "a 1 kHz update rate"), the one source the robot's
 * boards and the simulation run.
 *
 * Once per control period, from nothing but the board's sensors (joint encoders,
 * foot switches, optionally a yaw-rate gyro) and the plans it holds:
 *   - each foot switch is debounced (lls_servo_sense), which numbers the stances
 *     n of eqs. (2)-(4); events carry the hip and crank angle and the gyro's yaw
 *     of the first sample of the new state;
 *   - at a touch-down the leg goes to stance: the crank runs the eq. (1)
 *     trajectory (constant omega from its touch-down angle, the eq. (1) phase
 *     plus pi/2), the hip is free (the LLS pin joint) or, with a yaw hold in
 *     the stance plan and a gyro, holds the body's yaw on the gait's stance:
 *       tau_hip = s (kp (theta - theta_ref(t)) + kd (theta_dot - theta_dot_ref(t)));
 *   - at a lift-off the leg goes to swing: the hip recirculates to the plan's
 *     touch-down angle on a minimum-jerk profile, and the crank is reset to its
 *     next touch-down angle, turning forwards only;
 *   - every joint's setpoint goes to the impedance law
 *       tau = kp (q_des - q) + kd (qd_des - qd) + tau_ff           (lls_impedance_torque)
 *     which the caller evaluates at its own rate.
 * It never waits for the host: a plan that has not come by its touch-down is
 * replaced by the last one the leg holds, and counted.
 *
 * Embedded rules: no allocation (the caller owns lls_servo), no recursion,
 * bounded loops, time and every input passed in. Times [s], angles [rad].
 * Joint order: LLS_LEFT_HIP, LLS_LEFT_CRANK, LLS_RIGHT_HIP, LLS_RIGHT_CRANK.
 */
#ifndef LLS_FW_SERVO_H
#define LLS_FW_SERVO_H

#include <stdint.h>

#include "lls_fw/plan.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LLS_LEFT_HIP 0u
#define LLS_LEFT_CRANK 1u
#define LLS_RIGHT_HIP 2u
#define LLS_RIGHT_CRANK 3u
#define LLS_NUM_JOINTS 4u

/* The crank's reset profile in swing. */
#define LLS_RESET_RAMP_HOLD 0u   /* constant speed to the target, then held until touch-down */
#define LLS_RESET_HERMITE 1u     /* cubic with rate omega at both ends */

typedef struct {
    double min_reset_time;        /* [s], [LLS_MIN_MOVE_TIME_LOWER, _UPPER]: bounds the reset speed */
    uint8_t reset_profile;        /* LLS_RESET_RAMP_HOLD / LLS_RESET_HERMITE */
    uint8_t adapt_stance_time;    /* predict the swing from the measured stances */
    double stance_time_weight;    /* that prediction's exponential weight, (0, 1] */
} lls_crank_timing;

typedef struct {
    double min_recirculation_time; /* [s], [LLS_MIN_MOVE_TIME_LOWER, _UPPER] */
    uint8_t adapt_stance_time;
    double stance_time_weight;     /* (0, 1] */
} lls_swing_timing;

/* Bounds of the configured times [s]: a stance's first prediction, and the shortest crank reset
 * and hip recirculation (outside them the servo's references would overflow or divide by ~0). */
#define LLS_STEP_PERIOD_MAX 10.0
#define LLS_MIN_MOVE_TIME_LOWER 1.0e-3
#define LLS_MIN_MOVE_TIME_UPPER 1.0

/* What the board is configured with once (the plans bring the gains). */
typedef struct {
    double l0;                 /* eq. (1) rest length [m] > 0 */
    double l_dev;              /* eq. (1) crank length [m], [0, l0) */
    double step_period;        /* first prediction of a stance's duration [s], (0, LLS_STEP_PERIOD_MAX] */
    lls_crank_timing crank;
    lls_swing_timing swing;
    uint32_t debounce_samples; /* consecutive samples a new switch state must persist, >= 1 */
} lls_servo_config;

/* 0 if the configuration is valid, else a nonzero code naming the first bad field. */
typedef enum {
    LLS_CONFIG_OK = 0,
    LLS_CONFIG_L0 = 1,
    LLS_CONFIG_L_DEV = 2,
    LLS_CONFIG_STEP_PERIOD = 3,
    LLS_CONFIG_CRANK_TIMING = 4,
    LLS_CONFIG_SWING_TIMING = 5,
    LLS_CONFIG_DEBOUNCE = 6
} lls_config_result;
lls_config_result lls_servo_config_check(const lls_servo_config *config);

/* A debounced contact change. */
#define LLS_TOUCHDOWN 0u
#define LLS_LIFTOFF 1u
typedef struct {
    uint8_t kind;        /* LLS_TOUCHDOWN / LLS_LIFTOFF */
    uint8_t side;
    uint8_t has_yaw;     /* 1 if the board has a gyro (yaw is its integral) */
    double time;         /* [s] of the first sample of the new state */
    double hip_angle;    /* [rad] at that sample */
    double crank_angle;  /* [rad] at that sample */
    double yaw;          /* [rad] at that sample (0 without a gyro) */
    int64_t step_index;  /* the stance started (touch-down) or ended (lift-off) */
} lls_leg_event;

/* The sample the servo reads each period. */
typedef struct {
    double time;                        /* [s] */
    double position[LLS_NUM_JOINTS];    /* joint angles [rad] */
    uint8_t contact[LLS_NUM_SIDES];     /* raw foot switches */
    uint8_t has_yaw_rate;               /* 0 on a board without a gyro */
    double yaw_rate;                    /* the gyro's sample [rad/s] (NaN: held out) */
} lls_servo_input;

/* The impedance setpoint of one joint: tau = kp (position - q) + kd (velocity - qd) + effort. */
typedef struct {
    double position, velocity, effort, kp, kd;
} lls_joint_setpoint;

/* ---- the state (the caller owns it; read it, write it only through the functions) ---- */
typedef struct {
    uint8_t state;       /* the debounced contact */
    uint32_t count;      /* samples of a change under way */
    uint8_t first_has_yaw;
    double first_time, first_hip, first_crank, first_yaw;   /* its first sample */
} lls_debouncer;

typedef struct {
    double omega, phase_td;                /* the held stance plan's eq. (1) motion */
    double kp, kd, reset_fraction;         /* the held stance plan's PD and reset fraction */
    double expected_stance_time;           /* [s] */
    uint8_t in_stance;
    double t_td, alpha_td;                 /* stance: touch-down time, crank angle there */
    double t_lo, alpha_lo, reset_time, alpha_target;   /* swing reset */
} lls_crank_servo;

typedef struct {
    double kp, kd, inertia_feedforward, recirculation_fraction;
    double expected_stance_time;           /* [s] */
    double target;                         /* touch-down hip angle [rad] */
    uint8_t in_stance;
    double t_td;
    double t0, q0, duration;               /* the minimum-jerk move under way */
} lls_hip_servo;

typedef struct {
    uint8_t active;      /* 0: the hip is free */
    lls_stance_plan plan;
    double touchdown_time;
} lls_yaw_hold;

typedef struct {
    uint32_t plans_loaded, plans_repeated, stance_plans_late, swing_plans_late;
    uint32_t plans_rejected[LLS_PLAN_RESULT_COUNT];   /* by reason (index: lls_plan_result) */
} lls_servo_counters;

typedef struct {
    lls_servo_config config;
    lls_debouncer debounce[LLS_NUM_SIDES];
    int64_t step_index;                    /* the stance under way: 0 at start, +1 per touch-down */
    lls_stance_plan stance_plan[LLS_NUM_SIDES];
    lls_swing_plan swing_plan[LLS_NUM_SIDES];
    lls_crank_servo crank[LLS_NUM_SIDES];
    lls_hip_servo hip[LLS_NUM_SIDES];
    lls_yaw_hold yaw_hold[LLS_NUM_SIDES];
    uint8_t has_gyro, gyro_started, has_yaw_rate;
    double yaw, gyro_time, gyro_rate, yaw_rate;   /* the gyro's integral and its last samples */
    lls_servo_counters counters;
} lls_servo;

/* Start the servo at a sample with each leg's step-0 plans (they serve stances 0
 * and 1). Returns LLS_PLAN_LOADED, or the first plan's reason to refuse it (a
 * plan for the wrong leg: LLS_PLAN_BAD_SIDE); the servo is not usable then. */
lls_plan_result lls_servo_init(lls_servo *servo, const lls_servo_config *config, const lls_servo_input *input,
                               const lls_stance_plan stance[LLS_NUM_SIDES],
                               const lls_swing_plan swing[LLS_NUM_SIDES]);

/* Hold a new plan for its leg (LLS_PLAN_LOADED), a no-op for a re-send of the
 * held one (LLS_PLAN_REPEATED), or refuse it and keep the last (the reason).
 * A stance plan's crank motion takes effect at the leg's next touch-down; a
 * swing plan re-targets the hip at once (mid-swing: from the current reference). */
lls_plan_result lls_servo_load_stance(lls_servo *servo, const lls_stance_plan *plan, double time);
lls_plan_result lls_servo_load_swing(lls_servo *servo, const lls_swing_plan *plan, double time);

/* Feed one sample of the switches (and gyro); switch the legs at the events it
 * completes. Writes at most LLS_NUM_SIDES events (lift-offs first) and returns
 * how many. */
uint32_t lls_servo_sense(lls_servo *servo, const lls_servo_input *input, lls_leg_event events[LLS_NUM_SIDES]);

/* The four joints' setpoints at time [s]. */
void lls_servo_command(const lls_servo *servo, double time, lls_joint_setpoint out[LLS_NUM_JOINTS]);

/* Read-only views of the state. */
int64_t lls_servo_step_index(const lls_servo *servo);          /* the stance under way */
uint8_t lls_servo_contact(const lls_servo *servo, unsigned side);   /* debounced contact */
uint8_t lls_servo_in_stance(const lls_servo *servo, unsigned side); /* the leg's phase */
const lls_stance_plan *lls_servo_stance_plan(const lls_servo *servo, unsigned side);   /* held */
const lls_swing_plan *lls_servo_swing_plan(const lls_servo *servo, unsigned side);     /* held */
const lls_servo_counters *lls_servo_get_counters(const lls_servo *servo);

/* The impedance law on one joint [N m]:
 *   tau = kp (q_des + qd_des age - q) + kd (qd_des - qd) + tau_ff,
 * evaluated in the affine form (kp (q_des + qd_des age) + kd qd_des + tau_ff) - kp q - kd qd
 * that the simulator's actuators use. age [s]: how long before now the sample the
 * setpoint answers was taken (0: the law as written; bench streams: their age). */
double lls_impedance_torque(const lls_joint_setpoint *setpoint, double q, double qd, double age);

#ifdef __cplusplus
}
#endif
#endif
