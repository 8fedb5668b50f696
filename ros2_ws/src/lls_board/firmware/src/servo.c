/* The 1 kHz leg servo (servo.h): contact debounce, the stance/swing switch, the
 * eq. (1) crank trajectory, the hip recirculation, the stance yaw hold and the
 * impedance law.
 *
 * Every expression keeps the order of operations of the robot's reference
 * (the team's Python model it replaced), so that with -ffp-contract=off the
 * host and the board compute the same doubles.
 */
#include "lls_fw/servo.h"

#include <math.h>
#include <stddef.h>

#define LLS_PI 3.141592653589793
#define LLS_TWO_PI (2.0 * LLS_PI)
#define LLS_HALF_PI (LLS_PI / 2.0)
/* A stance shorter than this is not a measurement of the stance time [s]. */
#define LLS_MIN_MEASURED_STANCE 0.02
/* Tolerance of the crank's first touch-down angle at start [rad]. */
#define LLS_START_CRANK_TOLERANCE 0.05

static const unsigned HIP_CHANNEL[LLS_NUM_SIDES] = {LLS_LEFT_HIP, LLS_RIGHT_HIP};
static const unsigned CRANK_CHANNEL[LLS_NUM_SIDES] = {LLS_LEFT_CRANK, LLS_RIGHT_CRANK};

/* The larger of a and b, a on a tie (the reference's max(a, b)). */
static double larger(double a, double b)
{
    return b > a ? b : a;
}

static double side_sign(uint8_t side)
{
    return side == LLS_LEFT ? 1.0 : -1.0;
}

/* ------------------------------------------------------------------ configuration */
lls_config_result lls_servo_config_check(const lls_servo_config *c)
{
    if (!(isfinite(c->l0) && c->l0 > 0.0)) {
        return LLS_CONFIG_L0;
    }
    if (!(isfinite(c->l_dev) && c->l_dev >= 0.0 && c->l_dev < c->l0)) {
        return LLS_CONFIG_L_DEV;
    }
    if (!(c->step_period > 0.0 && c->step_period <= LLS_STEP_PERIOD_MAX)) {
        return LLS_CONFIG_STEP_PERIOD;
    }
    if (!(c->crank.min_reset_time >= LLS_MIN_MOVE_TIME_LOWER && c->crank.min_reset_time <= LLS_MIN_MOVE_TIME_UPPER
          && c->crank.stance_time_weight > 0.0 && c->crank.stance_time_weight <= 1.0
          && c->crank.reset_profile <= LLS_RESET_HERMITE)) {
        return LLS_CONFIG_CRANK_TIMING;
    }
    if (!(c->swing.min_recirculation_time >= LLS_MIN_MOVE_TIME_LOWER
          && c->swing.min_recirculation_time <= LLS_MIN_MOVE_TIME_UPPER && c->swing.stance_time_weight > 0.0
          && c->swing.stance_time_weight <= 1.0)) {
        return LLS_CONFIG_SWING_TIMING;
    }
    if (c->debounce_samples < 1u) {
        return LLS_CONFIG_DEBOUNCE;
    }
    return LLS_CONFIG_OK;
}

/* ------------------------------------------------------------------ crank (eq. 1) */
/* Crank angle at touch-down: the eq. (1) phase at t = 0 plus pi/2. */
static double touchdown_crank_angle(const lls_crank_servo *c)
{
    return (c->omega * 0.0 + c->phase_td) + LLS_HALF_PI;
}

/* The first angle >= alpha - tolerance that is congruent to td_angle mod 2 pi. */
static double next_touchdown_crank_angle(double alpha, double td_angle, double tolerance)
{
    const double k = ceil((alpha - tolerance - td_angle) / LLS_TWO_PI);
    return td_angle + k * LLS_TWO_PI;
}

/* (angle, rate) of the cubic from (q0, rate) to (q1, rate) in duration, then on at rate. */
static void hermite_reset(double q0, double q1, double rate, double duration, double t, double *q, double *qd)
{
    if (t >= duration) {
        *q = q1 + rate * (t - duration);
        *qd = rate;
        return;
    }
    {
        const double s = (0.0 > t ? 0.0 : t) / duration;
        const double s2 = s * s, s3 = s2 * s;   /* products, not pow(): exact and the same on every libm */
        const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0, h10 = s3 - 2.0 * s2 + s;
        const double h01 = -2.0 * s3 + 3.0 * s2, h11 = s3 - s2;
        const double d00 = 6.0 * s2 - 6.0 * s, d10 = 3.0 * s2 - 4.0 * s + 1.0;
        const double d01 = -6.0 * s2 + 6.0 * s, d11 = 3.0 * s2 - 2.0 * s;
        const double m = rate * duration;
        *q = h00 * q0 + h10 * m + h01 * q1 + h11 * m;
        *qd = (d00 * q0 + d10 * m + d01 * q1 + d11 * m) / duration;
    }
}

static void crank_start_stance(lls_crank_servo *c, double time, double alpha_td)
{
    c->in_stance = 1u;
    c->t_td = time;
    c->alpha_td = alpha_td;
}

static void crank_start_swing(lls_crank_servo *c, const lls_crank_timing *timing, double time, double alpha_ref)
{
    double min_distance;
    c->in_stance = 0u;
    c->t_lo = time;
    c->alpha_lo = alpha_ref;
    c->reset_time = larger(c->reset_fraction * c->expected_stance_time, timing->min_reset_time);
    /* A monotone cubic needs a distance >= omega T / 3, else one more turn. */
    min_distance = c->omega * c->reset_time / 3.0;
    c->alpha_target = next_touchdown_crank_angle(alpha_ref + min_distance, touchdown_crank_angle(c), 0.0);
}

static void crank_reference(const lls_crank_servo *c, const lls_crank_timing *timing, double time, double *q,
                            double *qd)
{
    double t;
    if (c->in_stance) {
        /* eq. (1): the crank turns at omega from its touch-down angle. */
        *q = c->alpha_td + c->omega * (time - c->t_td);
        *qd = c->omega;
        return;
    }
    t = time - c->t_lo;
    if (timing->reset_profile == LLS_RESET_RAMP_HOLD) {
        const double speed = (c->alpha_target - c->alpha_lo) / c->reset_time;
        if (t >= c->reset_time) {
            *q = c->alpha_target;
            *qd = 0.0;
            return;
        }
        *q = c->alpha_lo + speed * t;
        *qd = speed;
        return;
    }
    hermite_reset(c->alpha_lo, c->alpha_target, c->omega, c->reset_time, t, q, qd);
}

static double updated_stance_time(double expected, double measured, uint8_t adapt, double weight)
{
    if (adapt && measured > LLS_MIN_MEASURED_STANCE) {
        return weight * measured + (1.0 - weight) * expected;
    }
    return expected;
}

static void crank_on_event(lls_crank_servo *c, const lls_crank_timing *timing, const lls_leg_event *e)
{
    if (e->kind == LLS_TOUCHDOWN && !c->in_stance) {
        crank_start_stance(c, e->time, c->alpha_target);
    } else if (e->kind == LLS_LIFTOFF && c->in_stance) {
        double q, qd;
        c->expected_stance_time = updated_stance_time(c->expected_stance_time, e->time - c->t_td,
                                                      timing->adapt_stance_time, timing->stance_time_weight);
        crank_reference(c, timing, e->time, &q, &qd);
        crank_start_swing(c, timing, e->time, q);
    }
}

static void crank_set_plan(lls_crank_servo *c, const lls_stance_plan *plan)
{
    c->omega = plan->omega;
    c->phase_td = plan->crank_phase_td;
    c->kp = plan->kp;
    c->kd = plan->kd;
    c->reset_fraction = plan->reset_fraction;
}

static void crank_init(lls_crank_servo *c, const lls_servo_config *config, const lls_stance_plan *plan,
                       uint8_t in_stance, double time, double crank_now)
{
    crank_set_plan(c, plan);
    c->expected_stance_time = config->step_period;
    c->t_td = c->alpha_td = c->t_lo = c->alpha_lo = c->reset_time = c->alpha_target = 0.0;
    if (in_stance) {
        crank_start_stance(c, time,
                           next_touchdown_crank_angle(crank_now, touchdown_crank_angle(c), LLS_START_CRANK_TOLERANCE));
    } else {
        crank_start_swing(c, &config->crank, time, crank_now);
    }
}

/* ------------------------------------------------------------------ hip (swing) */
/* (q, qd, qdd) of the minimum-jerk move from q0 to q1 in duration, at time t (clamped). */
static void minimum_jerk(double q0, double q1, double duration, double t, double *q, double *qd, double *qdd)
{
    double s, d;
    if (t >= duration) {
        *q = q1;
        *qd = *qdd = 0.0;
        return;
    }
    if (t <= 0.0) {
        *q = q0;
        *qd = *qdd = 0.0;
        return;
    }
    s = t / duration;
    d = q1 - q0;
    /* 10 s^3 - 15 s^4 + 6 s^5 and its derivatives, in Horner form. */
    *q = q0 + d * s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
    *qd = d * s * s * (30.0 + s * (-60.0 + 30.0 * s)) / duration;
    *qdd = d * s * (60.0 + s * (-180.0 + 120.0 * s)) / (duration * duration);
}

static double hip_duration(const lls_hip_servo *h, const lls_swing_timing *timing)
{
    return larger(h->recirculation_fraction * h->expected_stance_time, timing->min_recirculation_time);
}

static void hip_start_swing(lls_hip_servo *h, const lls_swing_timing *timing, double time, double q_start)
{
    h->in_stance = 0u;
    h->t0 = time;
    h->q0 = q_start;
    h->duration = hip_duration(h, timing);
}

static void hip_reference(const lls_hip_servo *h, double time, double *q, double *qd, double *qdd)
{
    minimum_jerk(h->q0, h->target, h->duration, time - h->t0, q, qd, qdd);
}

static void hip_set_target(lls_hip_servo *h, const lls_swing_timing *timing, double hip_angle, double time)
{
    if (!h->in_stance && hip_angle != h->target) {
        double q, qd, qdd;
        const double elapsed = time - h->t0;
        hip_reference(h, time, &q, &qd, &qdd);
        h->q0 = q;
        h->t0 = time;
        h->duration = larger(h->duration - elapsed, timing->min_recirculation_time);
    }
    h->target = hip_angle;
}

static void hip_on_event(lls_hip_servo *h, const lls_swing_timing *timing, const lls_leg_event *e)
{
    if (e->kind == LLS_TOUCHDOWN) {
        h->in_stance = 1u;
        h->t_td = e->time;
    } else if (e->kind == LLS_LIFTOFF && h->in_stance) {
        h->expected_stance_time = updated_stance_time(h->expected_stance_time, e->time - h->t_td,
                                                      timing->adapt_stance_time, timing->stance_time_weight);
        hip_start_swing(h, timing, e->time, e->hip_angle);
    }
}

static void hip_set_gains(lls_hip_servo *h, const lls_swing_plan *plan)
{
    h->kp = plan->kp;
    h->kd = plan->kd;
    h->inertia_feedforward = plan->inertia_feedforward;
    h->recirculation_fraction = plan->recirculation_fraction;
}

static void hip_init(lls_hip_servo *h, const lls_servo_config *config, const lls_swing_plan *plan,
                     uint8_t in_stance, double time, double hip_now)
{
    hip_set_gains(h, plan);
    h->expected_stance_time = config->step_period;
    h->target = plan->hip_target;
    h->in_stance = in_stance;
    h->t_td = time;
    h->t0 = h->q0 = h->duration = 0.0;
    if (!in_stance) {
        hip_start_swing(h, &config->swing, time, hip_now);
    }
}

/* ------------------------------------------------------------------ stance yaw hold */
/* (theta_ref, theta_dot_ref) t after the touch-down: the cubic from (theta_td,
 * theta_dot_td) to its mirror image at the stance time, held at the ends. */
static void yaw_reference(const lls_stance_plan *p, double t, double *theta, double *rate)
{
    const double T = p->stance_time;
    const double x = t / T;
    const double lower = 0.0 > x ? 0.0 : x;
    const double s = 1.0 < lower ? 1.0 : lower;
    const double th0 = p->yaw_td, w0 = p->yaw_rate_td;
    const double h00_h01 = 1.0 - s * s * (6.0 - 4.0 * s);   /* h00 - h01 = 1 - 6 s^2 + 4 s^3 */
    const double h10_h11 = s * (1.0 - s);                   /* h10 - h11 = s - s^2 */
    const double d_h00_h01 = -12.0 * s * (1.0 - s) / T;
    const double d_h10_h11 = 1.0 - 2.0 * s;
    *theta = th0 * h00_h01 + w0 * T * h10_h11;
    *rate = th0 * d_h00_h01 + w0 * d_h10_h11;
}

static void yaw_hold_start(lls_yaw_hold *hold, const lls_stance_plan *plan, double touchdown_time)
{
    hold->active = (uint8_t)(plan->yaw_kp > 0.0 || plan->yaw_kd > 0.0);
    hold->plan = *plan;
    hold->touchdown_time = touchdown_time;
}

/* The stance hip's torque on its leg [N m] (0: free hip, no hold or no gyro). */
static double yaw_hold_torque(const lls_servo *servo, unsigned side, double time)
{
    const lls_yaw_hold *hold = &servo->yaw_hold[side];
    const lls_stance_plan *p = &hold->plan;
    double theta_ref, rate_ref, s;
    if (!hold->active || !servo->gyro_started || !servo->has_yaw_rate) {
        return 0.0;
    }
    yaw_reference(p, time - hold->touchdown_time, &theta_ref, &rate_ref);
    s = side_sign((uint8_t)side);
    return s * (p->yaw_kp * (s * (servo->yaw - p->course) - theta_ref)
                + p->yaw_kd * (s * servo->yaw_rate - rate_ref));
}

/* ------------------------------------------------------------------ gyro */
static void gyro_update(lls_servo *servo, double time, double yaw_rate)
{
    const double rate = isfinite(yaw_rate) ? yaw_rate : servo->gyro_rate;
    if (!servo->gyro_started) {
        servo->gyro_started = 1u;
        servo->yaw = 0.0;
        servo->gyro_rate = 0.0;
    } else if (time > servo->gyro_time) {
        servo->yaw += 0.5 * (rate + servo->gyro_rate) * (time - servo->gyro_time);
    }
    servo->gyro_time = time;
    servo->gyro_rate = rate;
    if (isfinite(yaw_rate)) {
        servo->yaw_rate = yaw_rate;
        servo->has_yaw_rate = 1u;
    }
}

/* ------------------------------------------------------------------ contact debounce */
/* 1 (with the new state's first sample) once a change is accepted, else 0. */
static int debounce_update(lls_debouncer *d, uint8_t raw, double time, double hip, double crank, uint8_t has_yaw,
                           double yaw, uint32_t needed)
{
    if (raw == d->state) {
        d->count = 0u;
        return 0;
    }
    if (d->count == 0u) {
        d->first_time = time;
        d->first_hip = hip;
        d->first_crank = crank;
        d->first_yaw = yaw;
        d->first_has_yaw = has_yaw;
    }
    d->count += 1u;
    if (d->count < needed) {
        return 0;
    }
    d->state = raw;
    d->count = 0u;
    return 1;
}

/* Events of this sample in order: by time, lift-offs before touch-downs; left before right on a tie. */
static uint32_t detect_events(lls_servo *servo, const lls_servo_input *in, uint8_t has_yaw, double yaw,
                              lls_leg_event events[LLS_NUM_SIDES])
{
    uint32_t n = 0u;
    for (unsigned side = 0u; side < LLS_NUM_SIDES; ++side) {
        lls_debouncer *d = &servo->debounce[side];
        const uint8_t raw = (uint8_t)(in->contact[side] != 0u);
        if (raw == d->state && d->count == 0u) {
            continue;
        }
        if (debounce_update(d, raw, in->time, in->position[HIP_CHANNEL[side]], in->position[CRANK_CHANNEL[side]],
                            has_yaw, has_yaw ? yaw : 0.0, servo->config.debounce_samples)) {
            lls_leg_event *e = &events[n++];
            e->kind = d->state ? LLS_TOUCHDOWN : LLS_LIFTOFF;
            e->side = (uint8_t)side;
            e->has_yaw = d->first_has_yaw;
            e->time = d->first_time;
            e->hip_angle = d->first_hip;
            e->crank_angle = d->first_crank;
            e->yaw = d->first_yaw;
        }
    }
    if (n == 2u) {
        const lls_leg_event *a = &events[0], *b = &events[1];
        const int b_first = b->time < a->time || (b->time == a->time && b->kind == LLS_LIFTOFF
                                                  && a->kind == LLS_TOUCHDOWN);
        if (b_first) {
            const lls_leg_event first = *b;
            events[1] = *a;
            events[0] = first;
        }
    }
    for (uint32_t i = 0u; i < n; ++i) {
        if (events[i].kind == LLS_TOUCHDOWN) {
            servo->step_index += 1;
        }
        events[i].step_index = servo->step_index;
    }
    return n;
}

/* ------------------------------------------------------------------ the servo */
lls_plan_result lls_servo_init(lls_servo *servo, const lls_servo_config *config, const lls_servo_input *input,
                               const lls_stance_plan stance[LLS_NUM_SIDES],
                               const lls_swing_plan swing[LLS_NUM_SIDES])
{
    lls_servo_counters zero_counters = {0};
    for (unsigned side = 0u; side < LLS_NUM_SIDES; ++side) {
        lls_plan_result r = lls_stance_plan_check(&stance[side], 0);
        if (r == LLS_PLAN_LOADED) {
            r = lls_swing_plan_check(&swing[side], 0);
        }
        if (r == LLS_PLAN_LOADED && (stance[side].side != side || swing[side].side != side)) {
            r = LLS_PLAN_BAD_SIDE;
        }
        if (r != LLS_PLAN_LOADED) {
            return r;
        }
    }
    servo->config = *config;
    servo->step_index = 0;
    servo->has_gyro = input->has_yaw_rate;
    servo->gyro_started = servo->has_yaw_rate = 0u;
    servo->yaw = servo->gyro_time = servo->gyro_rate = servo->yaw_rate = 0.0;
    servo->counters = zero_counters;
    for (unsigned side = 0u; side < LLS_NUM_SIDES; ++side) {
        const uint8_t contact = (uint8_t)(input->contact[side] != 0u);
        lls_debouncer *d = &servo->debounce[side];
        d->state = contact;
        d->count = 0u;
        d->first_has_yaw = 0u;
        d->first_time = d->first_hip = d->first_crank = d->first_yaw = 0.0;
        servo->stance_plan[side] = stance[side];
        servo->swing_plan[side] = swing[side];
        crank_init(&servo->crank[side], config, &stance[side], contact, input->time,
                   input->position[CRANK_CHANNEL[side]]);
        hip_init(&servo->hip[side], config, &swing[side], contact, input->time, input->position[HIP_CHANNEL[side]]);
        servo->yaw_hold[side].active = 0u;
        servo->yaw_hold[side].plan = stance[side];
        servo->yaw_hold[side].touchdown_time = input->time;
        if (contact) {
            yaw_hold_start(&servo->yaw_hold[side], &stance[side], input->time);
        }
    }
    return LLS_PLAN_LOADED;
}

static lls_plan_result refuse(lls_servo *servo, lls_plan_result reason)
{
    servo->counters.plans_rejected[reason] += 1u;
    return reason;
}

lls_plan_result lls_servo_load_stance(lls_servo *servo, const lls_stance_plan *plan, double time)
{
    lls_plan_result r;
    const lls_stance_plan *held = plan->side < LLS_NUM_SIDES ? &servo->stance_plan[plan->side] : NULL;
    (void)time;
    if (held != NULL && lls_stance_plan_equal(plan, held)) {
        servo->counters.plans_repeated += 1u;
        return LLS_PLAN_REPEATED;
    }
    r = lls_stance_plan_check(plan, servo->step_index);
    if (r == LLS_PLAN_LOADED && held != NULL && plan->step_index < held->step_index) {
        r = LLS_PLAN_STEP_PAST;
    }
    if (r != LLS_PLAN_LOADED) {
        return refuse(servo, r);
    }
    servo->stance_plan[plan->side] = *plan;
    crank_set_plan(&servo->crank[plan->side], plan);
    servo->counters.plans_loaded += 1u;
    return LLS_PLAN_LOADED;
}

lls_plan_result lls_servo_load_swing(lls_servo *servo, const lls_swing_plan *plan, double time)
{
    lls_plan_result r;
    const lls_swing_plan *held = plan->side < LLS_NUM_SIDES ? &servo->swing_plan[plan->side] : NULL;
    if (held != NULL && lls_swing_plan_equal(plan, held)) {
        servo->counters.plans_repeated += 1u;
        return LLS_PLAN_REPEATED;
    }
    r = lls_swing_plan_check(plan, servo->step_index);
    if (r == LLS_PLAN_LOADED && held != NULL && plan->step_index < held->step_index) {
        r = LLS_PLAN_STEP_PAST;
    }
    if (r != LLS_PLAN_LOADED) {
        return refuse(servo, r);
    }
    servo->swing_plan[plan->side] = *plan;
    hip_set_gains(&servo->hip[plan->side], plan);
    hip_set_target(&servo->hip[plan->side], &servo->config.swing, plan->hip_target, time);
    servo->counters.plans_loaded += 1u;
    return LLS_PLAN_LOADED;
}

/* A plan serves its own stance; the step-0 plans serve stances 0 and 1. */
static int on_time(int64_t plan_step, int64_t step)
{
    return plan_step == step || (plan_step == 0 && step <= 1);
}

static void switch_leg(lls_servo *servo, const lls_leg_event *e)
{
    const unsigned side = e->side;
    crank_on_event(&servo->crank[side], &servo->config.crank, e);
    hip_on_event(&servo->hip[side], &servo->config.swing, e);
    if (e->kind == LLS_TOUCHDOWN) {
        yaw_hold_start(&servo->yaw_hold[side], &servo->stance_plan[side], e->time);
        if (!on_time(servo->stance_plan[side].step_index, e->step_index)) {
            servo->counters.stance_plans_late += 1u;
        }
        if (!on_time(servo->swing_plan[side].step_index, e->step_index)) {
            servo->counters.swing_plans_late += 1u;
        }
    } else {
        servo->yaw_hold[side].active = 0u;
    }
}

uint32_t lls_servo_sense(lls_servo *servo, const lls_servo_input *in, lls_leg_event events[LLS_NUM_SIDES])
{
    uint32_t n;
    const uint8_t has_yaw = in->has_yaw_rate;
    if (has_yaw) {
        gyro_update(servo, in->time, in->yaw_rate);
    }
    n = detect_events(servo, in, has_yaw, servo->yaw, events);
    for (uint32_t i = 0u; i < n; ++i) {
        switch_leg(servo, &events[i]);
    }
    return n;
}

void lls_servo_command(const lls_servo *servo, double time, lls_joint_setpoint out[LLS_NUM_JOINTS])
{
    for (unsigned side = 0u; side < LLS_NUM_SIDES; ++side) {
        const lls_hip_servo *h = &servo->hip[side];
        const lls_crank_servo *c = &servo->crank[side];
        lls_joint_setpoint *hip = &out[HIP_CHANNEL[side]];
        lls_joint_setpoint *crank = &out[CRANK_CHANNEL[side]];
        if (h->in_stance) {
            /* The stance hip is free (zero impedance) but for its yaw hold's torque. */
            hip->position = hip->velocity = hip->kp = hip->kd = 0.0;
            hip->effort = yaw_hold_torque(servo, side, time);
        } else {
            double q, qd, qdd;
            hip_reference(h, time, &q, &qd, &qdd);
            hip->position = q;
            hip->velocity = qd;
            hip->effort = h->inertia_feedforward * qdd;
            hip->kp = h->kp;
            hip->kd = h->kd;
        }
        crank_reference(c, &servo->config.crank, time, &crank->position, &crank->velocity);
        crank->effort = 0.0;
        crank->kp = c->kp;
        crank->kd = c->kd;
    }
}

int64_t lls_servo_step_index(const lls_servo *servo)
{
    return servo->step_index;
}

uint8_t lls_servo_contact(const lls_servo *servo, unsigned side)
{
    return side < LLS_NUM_SIDES ? servo->debounce[side].state : 0u;
}

uint8_t lls_servo_in_stance(const lls_servo *servo, unsigned side)
{
    return side < LLS_NUM_SIDES ? servo->hip[side].in_stance : 0u;
}

const lls_stance_plan *lls_servo_stance_plan(const lls_servo *servo, unsigned side)
{
    return side < LLS_NUM_SIDES ? &servo->stance_plan[side] : NULL;
}

const lls_swing_plan *lls_servo_swing_plan(const lls_servo *servo, unsigned side)
{
    return side < LLS_NUM_SIDES ? &servo->swing_plan[side] : NULL;
}

const lls_servo_counters *lls_servo_get_counters(const lls_servo *servo)
{
    return &servo->counters;
}

double lls_impedance_torque(const lls_joint_setpoint *sp, double q, double qd, double age)
{
    const double offset = sp->kp * (sp->position + sp->velocity * age) + sp->kd * sp->velocity + sp->effort;
    return offset + (-sp->kp) * q + (-sp->kd) * qd;
}
