/* The board's validator of the host's plans (plan.h). */
#include "lls_fw/plan.h"

#include <math.h>

#define LLS_PI 3.141592653589793

static int all_finite(const double *values, unsigned n)
{
    for (unsigned i = 0; i < n; ++i) {
        if (!isfinite(values[i])) {
            return 0;
        }
    }
    return 1;
}

static int side_valid(uint8_t side)
{
    return side == LLS_LEFT || side == LLS_RIGHT;
}

static int step_in_range(int64_t step)
{
    return step >= 0 && step <= LLS_STEP_INDEX_MAX;
}

static int gains_valid(double kp, double kd)
{
    return kp > 0.0 && kp <= LLS_GAIN_KP_MAX && kd >= 0.0 && kd <= LLS_GAIN_KD_MAX;
}

static int fraction_valid(double fraction)
{
    return fraction > 0.0 && fraction <= 1.0;
}

/* The checks both kinds of plan start with, in order: the side, every field finite, the step's
 * range, the PD gains. */
static lls_plan_result common_problem(uint8_t side, const double *values, unsigned n, int64_t step, double kp,
                                      double kd)
{
    if (!side_valid(side)) {
        return LLS_PLAN_BAD_SIDE;
    }
    if (!all_finite(values, n)) {
        return LLS_PLAN_NOT_FINITE;
    }
    if (!step_in_range(step)) {
        return LLS_PLAN_STEP_PAST;
    }
    if (!gains_valid(kp, kd)) {
        return LLS_PLAN_GAIN_RANGE;
    }
    return LLS_PLAN_LOADED;
}

lls_plan_result lls_stance_plan_check(const lls_stance_plan *plan, int64_t current_step)
{
    const double values[] = {plan->omega, plan->crank_phase_td, plan->kp, plan->kd, plan->reset_fraction,
                             plan->yaw_kp, plan->yaw_kd, plan->yaw_td, plan->yaw_rate_td, plan->stance_time,
                             plan->course};
    const lls_plan_result common = common_problem(plan->side, values, sizeof values / sizeof values[0],
                                                  plan->step_index, plan->kp, plan->kd);
    if (common != LLS_PLAN_LOADED) {
        return common;
    }
    if (!(plan->omega > 0.0 && plan->omega <= LLS_OMEGA_MAX)) {
        return LLS_PLAN_OMEGA_RANGE;
    }
    if (!(plan->crank_phase_td >= -LLS_PI && plan->crank_phase_td <= LLS_PI)) {
        return LLS_PLAN_PHASE_RANGE;
    }
    if (!fraction_valid(plan->reset_fraction)) {
        return LLS_PLAN_FRACTION_RANGE;
    }
    if (!(plan->yaw_kp >= 0.0 && plan->yaw_kp <= LLS_GAIN_KP_MAX && plan->yaw_kd >= 0.0
          && plan->yaw_kd <= LLS_GAIN_KD_MAX)) {
        return LLS_PLAN_GAIN_RANGE;
    }
    if (!(fabs(plan->yaw_td) <= LLS_YAW_TD_MAX && fabs(plan->yaw_rate_td) <= LLS_YAW_RATE_TD_MAX
          && plan->stance_time > 0.0 && plan->stance_time <= LLS_STANCE_TIME_MAX)) {
        return LLS_PLAN_YAW_RANGE;
    }
    if (plan->step_index < current_step) {
        return LLS_PLAN_STEP_PAST;
    }
    return LLS_PLAN_LOADED;
}

lls_plan_result lls_swing_plan_check(const lls_swing_plan *plan, int64_t current_step)
{
    const double values[] = {plan->hip_target, plan->kp, plan->kd, plan->inertia_feedforward,
                             plan->recirculation_fraction};
    const lls_plan_result common = common_problem(plan->side, values, sizeof values / sizeof values[0],
                                                  plan->step_index, plan->kp, plan->kd);
    if (common != LLS_PLAN_LOADED) {
        return common;
    }
    {
        /* The hip target on the leg's own side: + for the left leg, - for the right. */
        const double own_side = plan->side == LLS_LEFT ? plan->hip_target : -plan->hip_target;
        if (!(own_side > 0.0 && own_side < LLS_HIP_TARGET_MAX)) {
            return LLS_PLAN_ANGLE_RANGE;
        }
    }
    if (!(plan->inertia_feedforward >= 0.0 && plan->inertia_feedforward <= LLS_FEEDFORWARD_MAX)) {
        return LLS_PLAN_GAIN_RANGE;
    }
    if (!fraction_valid(plan->recirculation_fraction)) {
        return LLS_PLAN_FRACTION_RANGE;
    }
    if (plan->step_index < current_step) {
        return LLS_PLAN_STEP_PAST;
    }
    return LLS_PLAN_LOADED;
}

int lls_stance_plan_equal(const lls_stance_plan *a, const lls_stance_plan *b)
{
    return a->side == b->side && a->step_index == b->step_index && a->omega == b->omega
           && a->crank_phase_td == b->crank_phase_td && a->kp == b->kp && a->kd == b->kd
           && a->reset_fraction == b->reset_fraction && a->yaw_kp == b->yaw_kp && a->yaw_kd == b->yaw_kd
           && a->yaw_td == b->yaw_td && a->yaw_rate_td == b->yaw_rate_td && a->stance_time == b->stance_time
           && a->course == b->course;
}

int lls_swing_plan_equal(const lls_swing_plan *a, const lls_swing_plan *b)
{
    return a->side == b->side && a->step_index == b->step_index && a->hip_target == b->hip_target
           && a->kp == b->kp && a->kd == b->kd && a->inertia_feedforward == b->inertia_feedforward
           && a->recirculation_fraction == b->recirculation_fraction;
}
