/* The plans the host sends the board's leg servo, and the board's validator of them.
 *
 * One stance plan and one swing plan per leg and stance, tagged with the
 * stance they are for (step_index, the stance index n of the paper's eqs. 2-4):
 *   - lls_stance_plan: the crank motion of eq. (1) from that leg's touch-down
 *     of stance n (omega, the eq. (1) phase at touch-down), the crank PD, how
 *     fast the crank is reset in the swing after it, and the stance hip's yaw
 *     hold (gains 0: the free hip of the LLS model);
 *   - lls_swing_plan: the hip recirculation towards the touch-down of stance n.
 * Units SI and radians. The host's dataclasses of the same fields are
 * lls_control.leg_plans.StancePlan / SwingPlan; the wire layouts are
 * docs/serial_protocol.md (STANCE_PLAN, SWING_PLAN).
 *
 * lls_plan_check() names what is wrong with a plan instead of failing: a bad
 * plan is counted and dropped, and the leg keeps its last one. Its codes are
 * the PLAN_ACK result byte of the protocol.
 */
#ifndef LLS_FW_PLAN_H
#define LLS_FW_PLAN_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Legs. Any other byte is a bad side (LLS_PLAN_BAD_SIDE). */
#define LLS_LEFT 0u
#define LLS_RIGHT 1u
#define LLS_NUM_SIDES 2u

/* Bounds the board accepts (wider than any gait, tighter than the hardware's). */
#define LLS_OMEGA_MAX 200.0            /* crank speed [rad/s] */
#define LLS_GAIN_KP_MAX 1000.0         /* [N m/rad] */
#define LLS_GAIN_KD_MAX 100.0          /* [N m s/rad] */
#define LLS_FEEDFORWARD_MAX 1.0        /* hip inertia feed-forward [kg m^2] */
#define LLS_HIP_TARGET_MAX 1.5707963267948966  /* |touch-down hip angle| < pi/2 [rad], on the leg's side */
#define LLS_YAW_TD_MAX 1.5707963267948966      /* |yaw hold touch-down yaw| [rad] */
#define LLS_YAW_RATE_TD_MAX 50.0       /* |yaw hold touch-down yaw rate| [rad/s] */
#define LLS_STANCE_TIME_MAX 2.0        /* yaw hold stance time [s] */
#define LLS_STEP_INDEX_MAX 4294967295LL

/* A plan's verdict: the PLAN_ACK result byte (docs/serial_protocol.md). */
typedef enum {
    LLS_PLAN_LOADED = 0,
    LLS_PLAN_REPEATED = 1,        /* a re-send of the plan the leg holds: a no-op */
    LLS_PLAN_NOT_FINITE = 2,      /* NaN or inf in a field */
    LLS_PLAN_BAD_SIDE = 3,        /* neither left nor right */
    LLS_PLAN_OMEGA_RANGE = 4,     /* omega outside (0, LLS_OMEGA_MAX] */
    LLS_PLAN_PHASE_RANGE = 5,     /* crank phase outside [-pi, pi] */
    LLS_PLAN_ANGLE_RANGE = 6,     /* hip target not in (0, pi/2) on the leg's own side */
    LLS_PLAN_GAIN_RANGE = 7,      /* a gain or the feed-forward out of range */
    LLS_PLAN_FRACTION_RANGE = 8,  /* a timing fraction outside (0, 1] */
    LLS_PLAN_STEP_PAST = 9,       /* for a stance that has already started */
    LLS_PLAN_YAW_RANGE = 10,      /* the yaw hold's reference out of range */
    LLS_PLAN_RESULT_COUNT = 11
} lls_plan_result;

typedef struct {
    uint8_t side;            /* LLS_LEFT / LLS_RIGHT */
    int64_t step_index;      /* stance n, in [0, 2^32 - 1] */
    double omega;            /* eq. (1) crank speed [rad/s], (0, LLS_OMEGA_MAX] */
    double crank_phase_td;   /* eq. (1) phase at touch-down [rad], [-pi, pi] */
    double kp;               /* crank PD [N m/rad], (0, LLS_GAIN_KP_MAX] */
    double kd;               /* [N m s/rad], [0, LLS_GAIN_KD_MAX] */
    double reset_fraction;   /* part of the predicted swing for the crank reset, (0, 1] */
    double yaw_kp;           /* stance hip yaw hold [N m/rad] >= 0 (0 and yaw_kd 0: free hip) */
    double yaw_kd;           /* [N m s/rad] >= 0 */
    double yaw_td;           /* the gait's touch-down yaw [rad], paper frame */
    double yaw_rate_td;      /* the gait's touch-down yaw rate [rad/s] */
    double stance_time;      /* the gait's stance time [s], (0, LLS_STANCE_TIME_MAX] */
    double course;           /* the course's yaw in the gyro's frame [rad] */
} lls_stance_plan;

typedef struct {
    uint8_t side;
    int64_t step_index;
    double hip_target;              /* hip joint angle at touch-down [rad]: + left, - right */
    double kp;                      /* hip PD [N m/rad], (0, LLS_GAIN_KP_MAX] */
    double kd;                      /* [N m s/rad] */
    double inertia_feedforward;     /* [kg m^2], [0, LLS_FEEDFORWARD_MAX] */
    double recirculation_fraction;  /* part of the predicted swing to reach the target, (0, 1] */
} lls_swing_plan;

/* LLS_PLAN_LOADED if the board may execute the plan with its stance counter at
 * current_step, else the first reason it may not (checked in the order of the
 * lls_plan_result list: side, finiteness, step range, gains, then the kind's fields,
 * then a step already past). */
lls_plan_result lls_stance_plan_check(const lls_stance_plan *plan, int64_t current_step);
lls_plan_result lls_swing_plan_check(const lls_swing_plan *plan, int64_t current_step);

/* 1 if every field of a equals b's (a re-send), else 0. */
int lls_stance_plan_equal(const lls_stance_plan *a, const lls_stance_plan *b);
int lls_swing_plan_equal(const lls_swing_plan *a, const lls_swing_plan *b);

#ifdef __cplusplus
}
#endif
#endif
