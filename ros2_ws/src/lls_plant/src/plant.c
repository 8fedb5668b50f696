/* The plant around mj_step (plant.h). Every expression keeps the order of the
 * team's Python model it replaced (lls_sim.mujoco_model.robot_sim), so the runs
 * are the same to the bit. */
#include "lls_plant/plant.h"

#include "lls_plant/hypot2.h"

#include <math.h>
#include <string.h>

static double larger(double a, double b)   /* Python's max(a, b) */
{
    return b > a ? b : a;
}

static double smaller(double a, double b)  /* Python's min(a, b) */
{
    return b < a ? b : a;
}

void lls_plant_init(lls_plant *p, const lls_plant_config *config, mjModel *m, mjData *d, uint8_t has_gyro)
{
    memset(p, 0, sizeof *p);
    p->config = *config;
    p->m = m;
    p->d = d;
    p->has_gyro = has_gyro;
    p->motors_enabled = 1u;
    lls_plant_reset(p);
}

void lls_plant_reset(lls_plant *p)
{
    memset(p->setpoint, 0, sizeof p->setpoint);
    memset(p->setpoint_time, 0, sizeof p->setpoint_time);
    p->push_force[0] = p->push_force[1] = p->push_torque = 0.0;
    p->push_until = -1.0;
    p->stance = LLS_NO_STANCE;
    p->switch_armed = 0u;
    p->grip_peak = 0.0;
    p->grip_lost = 0u;
    p->n_transitions = p->transitions_dropped = 0u;
    p->gyro_time = NAN;
}

/* ------------------------------------------------------------------ feet */
static void release(lls_plant *p, int32_t side)
{
    p->d->eq_active[p->config.pin_eq[side]] = 0;
}

/* Pin a foot where it is now (the kinematics refreshed first: after mj_step xpos is the last step's). */
static void pin(lls_plant *p, int32_t side, double anchor[3])
{
    const int32_t eq = p->config.pin_eq[side], body = p->config.foot_body[side];
    mjtNum *data = p->m->eq_data + (size_t)eq * mjNEQDATA;
    mj_kinematics(p->m, p->d);
    for (int k = 0; k < 3; ++k) {
        data[3 + k] = p->d->xpos[3 * body + k];
        anchor[k] = data[3 + k];
    }
    p->d->eq_active[eq] = 1;
}

static void set_stance_damper(lls_plant *p, int32_t stance)
{
    if (!p->config.damper_on_stance_only) {
        return;
    }
    for (int32_t side = 0; side < 2; ++side) {
        p->m->tendon_damping[p->config.damper_tendon[side]] = side == stance ? p->config.damping : 0.0;
    }
}

void lls_plant_start_stance(lls_plant *p, int32_t side, uint8_t armed)
{
    double anchor[3];
    release(p, 0);
    release(p, 1);
    pin(p, side, anchor);
    p->stance = side;
    p->switch_armed = armed;
    set_stance_damper(p, side);
}

void lls_plant_release_all(lls_plant *p)
{
    release(p, 0);
    release(p, 1);
    p->stance = LLS_NO_STANCE;
}

/* Index of the pin's first constraint row in efc_*, or -1 if the last step did not hold it. */
static int constraint_row(const lls_plant *p, int32_t eq)
{
    int active_before = 0, row;
    for (int32_t i = 0; i < eq; ++i) {
        active_before += p->d->eq_active[i] != 0;
    }
    row = 3 * active_before;
    if (row + 2 < p->d->nefc && p->d->efc_type[row] == mjCNSTR_EQUALITY && p->d->efc_id[row] == eq) {
        return row;
    }
    return -1;
}

void lls_plant_pin_force(const lls_plant *p, int32_t side, double force[2])
{
    const int row = constraint_row(p, p->config.pin_eq[side]);
    force[0] = row < 0 ? 0.0 : p->d->efc_force[row];
    force[1] = row < 0 ? 0.0 : p->d->efc_force[row + 1];
}

static void check_grip(lls_plant *p)
{
    double f[2], force;
    lls_plant_pin_force(p, p->stance, f);
    force = lls_hypot2(f[0], f[1]);
    if (force > p->grip_peak) {
        p->grip_peak = force;
    }
    if (force > p->config.grip_force) {
        p->grip_lost = 1u;
        p->grip_loss_side = (uint8_t)p->stance;
        p->grip_loss_time = p->d->time;
        p->grip_loss_force = force;
        lls_plant_release_all(p);
    }
}

/* The release mechanism: swap the feet when the stance leg's spring force returns to zero. */
static void update_stance_switch(lls_plant *p)
{
    double force;
    int32_t lifted, planted;
    lls_stance_transition *t;
    double anchor[3];
    if (p->stance == LLS_NO_STANCE) {
        return;
    }
    force = -p->config.stiffness * p->d->qpos[p->config.piston_qpos_adr[p->stance]];
    if (!p->switch_armed) {
        p->switch_armed = (uint8_t)(force > p->config.arming_force);
        return;
    }
    if (force > p->config.liftoff_force) {
        return;
    }
    lifted = p->stance;
    planted = 1 - lifted;
    release(p, lifted);
    pin(p, planted, anchor);
    p->stance = planted;
    p->switch_armed = 0u;
    set_stance_damper(p, planted);
    if (p->n_transitions == LLS_PLANT_TRANSITIONS) {
        p->transitions_dropped += 1u;
        return;
    }
    t = &p->transitions[p->n_transitions++];
    t->time = p->d->time;
    t->lifted = (uint8_t)lifted;
    t->planted = (uint8_t)planted;
    memcpy(t->anchor, anchor, sizeof anchor);
}

/* ------------------------------------------------------------------ drives, casters */
/* (lo, hi) joint torque [N m] the drive can give at joint speed w [rad/s]. */
static void torque_limits(const lls_drive *dr, double w, double *lo, double *hi)
{
    const double back_emf = dr->torque_constant * dr->ratio * w;
    const double i_max = smaller(dr->current, (dr->voltage - back_emf) / dr->resistance);
    const double i_min = larger(-dr->current, (-dr->voltage - back_emf) / dr->resistance);
    *lo = dr->torque_gain * i_min;
    *hi = larger(*lo, dr->torque_gain * i_max);
}

static void actuate(lls_plant *p)
{
    const mjModel *m = p->m;
    mjData *d = p->d;
    for (int i = 0; i < LLS_PLANT_JOINTS; ++i) {
        mjtNum *bias = m->actuator_biasprm + (size_t)i * mjNBIAS;
        mjtNum *range = m->actuator_forcerange + 2 * (size_t)i;
        if (!p->motors_enabled) {
            d->ctrl[i] = bias[1] = bias[2] = range[0] = range[1] = 0.0;
            continue;
        }
        {
            const lls_joint_setpoint *sp = &p->setpoint[i];
            double age = d->time - p->setpoint_time[i];
            double lo, hi;
            age = age < p->config.on_time_age ? 0.0 : smaller(age, p->config.max_setpoint_age);
            d->ctrl[i] = sp->kp * (sp->position + sp->velocity * age) + sp->kd * sp->velocity + sp->effort;
            bias[1] = -sp->kp;
            bias[2] = -sp->kd;
            torque_limits(&p->config.drive[i], d->qvel[p->config.dof_adr[i]], &lo, &hi);
            range[0] = lo;
            range[1] = hi;
        }
    }
}

static void apply_body_forces(lls_plant *p)
{
    mjData *d = p->d;
    const lls_plant_config *c = &p->config;
    const double vx = d->qvel[c->root_dof_adr[0]], vy = d->qvel[c->root_dof_adr[1]];
    const double wz = d->qvel[c->root_dof_adr[2]];
    const double speed = lls_hypot2(vx, vy);
    const double scale = c->caster_force / larger(speed, c->caster_speed_reg);
    double fx = -scale * vx, fy = -scale * vy;
    double tz = -c->caster_yaw_torque * wz / larger(fabs(wz), c->caster_speed_reg / 0.05);
    mjtNum *xf = d->xfrc_applied + 6 * (size_t)c->torso_body;
    if (d->time < p->push_until) {
        fx += p->push_force[0];
        fy += p->push_force[1];
        tz += p->push_torque;
    }
    xf[0] = fx;
    xf[1] = fy;
    xf[5] = tz;
}

void lls_plant_step(lls_plant *p)
{
    actuate(p);
    apply_body_forces(p);
    for (int32_t s = 0; s < p->config.substeps; ++s) {
        mj_step(p->m, p->d);
        if (p->stance != LLS_NO_STANCE) {
            check_grip(p);
        }
        update_stance_switch(p);
    }
}

/* ------------------------------------------------------------------ sensors */
void lls_plant_set_gyro_errors(lls_plant *p, const double *errors, uint32_t count)
{
    p->gyro_errors = errors;
    p->gyro_count = count;
    p->gyro_next = 0u;
}

int lls_plant_gyro_reading(lls_plant *p, double *value)
{
    const double now = p->d->time;
    if (p->gyro_time != now) {            /* one draw per period, whoever asks first (NaN: none yet) */
        if (p->gyro_next == p->gyro_count) {
            return 0;
        }
        p->gyro_time = now;
        p->gyro_value = p->d->qvel[p->config.root_dof_adr[2]] + p->gyro_errors[p->gyro_next++];
    }
    *value = p->gyro_value;
    return 1;
}

int lls_plant_servo_input(lls_plant *p, lls_servo_input *in)
{
    const lls_plant_config *c = &p->config;
    in->has_yaw_rate = p->has_gyro;
    if (p->has_gyro && !lls_plant_gyro_reading(p, &in->yaw_rate)) {
        return 0;
    }
    in->time = p->d->time;
    for (int i = 0; i < LLS_PLANT_JOINTS; ++i) {
        const double r = c->encoder_resolution[i];
        in->position[i] = nearbyint(p->d->qpos[c->qpos_adr[i]] / r) * r;
    }
    in->contact[0] = (uint8_t)(p->d->eq_active[c->pin_eq[0]] != 0);
    in->contact[1] = (uint8_t)(p->d->eq_active[c->pin_eq[1]] != 0);
    return 1;
}
