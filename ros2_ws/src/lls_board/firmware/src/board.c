/* The motor board's state machine (board.h).
 *
 * A port of lls_sim/board/board_firmware.py (BoardFirmware) with its order of
 * operations and its arithmetic, so that with -ffp-contract=off the currents,
 * torques and frames are the model's to the bit. Where the model leans on
 * Python (unbounded lists, exceptions) the comments say what the C does instead.
 */
#include "lls_fw/board.h"

#include <math.h>
#include <string.h>

#define LLS_PI 3.141592653589793
/* The model's slack on its time comparisons [s]. */
#define LLS_TIME_SLACK 1e-9
/* PLAN_ACK's leg byte for a plan whose leg is neither left nor right (the model's). */
#define LLS_ACK_BAD_LEG 0xFFu

/* ------------------------------------------------------------------ arithmetic */
/* numpy.clip(x, lo, hi) for one float64: max then min, a NaN x passes through. */
static double clip(double x, double lo, double hi)
{
    const double m = isnan(x) ? x : (x > lo ? x : lo);
    return isnan(m) ? m : (m < hi ? m : hi);
}

/* int(round(seconds * 1e6)): microseconds, ties to even (nearbyint in the default rounding mode). */
static uint64_t microseconds(double seconds)
{
    const double us = nearbyint(seconds * 1e6);
    if (!(us >= 0.0)) {
        return 0u;                 /* before the boot, or NaN: the model could not send it at all */
    }
    if (us >= 18446744073709551616.0) {
        return UINT64_MAX;
    }
    return (uint64_t)us;
}

/* Board time [us since boot] of time t [s]. */
static uint64_t board_time_us(const lls_board *b, double t)
{
    return microseconds(t - b->boot_time);
}

/* protocol.age_us: how long before now_us the wrapping 32-bit sample_us was; 0 if it is ahead. */
static uint32_t age_us(uint64_t now_us, uint32_t sample_us)
{
    const uint32_t age = (uint32_t)((uint32_t)(now_us & 0xFFFFFFFFu) - sample_us);
    return age >= 0x80000000u ? 0u : age;
}

/* ------------------------------------------------------------------ TX ring */
static void tx_push(lls_board *b, const uint8_t *data, size_t n)
{
    size_t tail = (b->tx_head + b->tx_count) % LLS_BOARD_TX_CAPACITY;
    const size_t first = n < LLS_BOARD_TX_CAPACITY - tail ? n : LLS_BOARD_TX_CAPACITY - tail;
    memcpy(&b->tx[tail], data, first);
    if (n > first) {
        memcpy(&b->tx[0], data + first, n - first);
    }
    b->tx_count += (uint32_t)n;
}

/* Number and queue one frame; one that does not fit is dropped whole (its number spent). */
static void queue_frame(lls_board *b, const lls_message *message)
{
    uint8_t frame[LLS_FRAME_MAX_WIRE];
    size_t n;
    b->tx_seq = (uint16_t)(b->tx_seq + 1u);
    n = lls_frame_encode(message, b->tx_seq, frame, sizeof frame);
    if (n == 0u || n > LLS_BOARD_TX_CAPACITY - b->tx_count) {
        b->counters.tx_dropped_frames += 1u;
        return;
    }
    tx_push(b, frame, n);
    b->counters.tx_frames += 1u;
    b->counters.tx_bytes += (uint32_t)n;
}

/* ------------------------------------------------------------------ lifecycle */
void lls_board_default_params(lls_board_params *params)
{
    params->watchdog = 0.2;
    params->control_dt = 0.001;
    params->stream_timeout = 0.02;
    params->state_decimation = 5u;
    params->event_repeats = 2u;
    params->firmware_version = 4u;
    params->board_id = 0u;
}

lls_board_params_result lls_board_params_check(const lls_board_params *p)
{
    if (!(isfinite(p->watchdog) && p->watchdog > 0.0 && nearbyint(p->watchdog * 1000.0) <= 65535.0)) {
        return LLS_BOARD_BAD_WATCHDOG;
    }
    if (!(isfinite(p->control_dt) && p->control_dt > 0.0)) {
        return LLS_BOARD_BAD_CONTROL_DT;
    }
    if (!(isfinite(p->stream_timeout) && p->stream_timeout > 0.0)) {
        return LLS_BOARD_BAD_STREAM_TIMEOUT;
    }
    if (p->state_decimation < 1u) {
        return LLS_BOARD_BAD_DECIMATION;
    }
    return LLS_BOARD_OK;
}

static void board_info(const lls_board *b, lls_message *m)
{
    memset(m, 0, sizeof *m);
    m->type = LLS_MSG_BOARD_INFO;
    m->board_info.firmware_version = b->params.firmware_version;
    m->board_info.motor_count = (uint8_t)LLS_NUM_MOTORS;
    m->board_info.board_id = b->params.board_id;
    m->board_info.watchdog_ms = (uint16_t)nearbyint(b->watchdog * 1000.0);   /* <= 65535: checked */
    m->board_info.boot_count = b->boot_count;
}

lls_board_params_result lls_board_boot(lls_board *board, const lls_board_params *params, double now)
{
    const lls_board_params_result r = lls_board_params_check(params);
    lls_board *b = board;
    uint32_t boot_count;
    lls_message info;
    if (r != LLS_BOARD_OK) {
        return r;
    }
    boot_count = b->boot_count + 1u;
    memset(b, 0, sizeof *b);
    b->params = *params;
    b->boot_count = boot_count;
    b->boot_time = now;
    b->watchdog = params->watchdog;
    b->decimation = params->state_decimation;
    b->faults = LLS_FAULT_RESET;
    b->last_heartbeat_at = now;
    b->yaw_rate = (double)NAN;
    lls_frame_decoder_init(&b->decoder, (uint8_t)LLS_PROTOCOL_VERSION);
    board_info(b, &info);
    queue_frame(b, &info);
    return LLS_BOARD_OK;
}

void lls_board_rx_error(lls_board *board)
{
    board->counters.rx_bad_frames += 1u;
    board->transient |= LLS_FAULT_RX_ERROR;
}

/* ------------------------------------------------------------------ plans */
static const lls_stance_plan *held_stance(const lls_board *b, uint8_t side)
{
    if (side >= LLS_NUM_SIDES) {
        return NULL;
    }
    if (b->has_servo) {
        return lls_servo_stance_plan(&b->servo, side);
    }
    return b->pending_stance_held[side] ? &b->pending_stance[side] : NULL;
}

static const lls_swing_plan *held_swing(const lls_board *b, uint8_t side)
{
    if (side >= LLS_NUM_SIDES) {
        return NULL;
    }
    if (b->has_servo) {
        return lls_servo_swing_plan(&b->servo, side);
    }
    return b->pending_swing_held[side] ? &b->pending_swing[side] : NULL;
}

static int has_all_plans(const lls_board *b)
{
    for (uint8_t side = 0u; side < LLS_NUM_SIDES; ++side) {
        if (held_stance(b, side) == NULL || held_swing(b, side) == NULL) {
            return 0;
        }
    }
    return 1;
}

/* The verdict's counters (the model's offer_plan after its validation). */
static lls_plan_result count_verdict(lls_board *b, lls_plan_result r)
{
    if (r == LLS_PLAN_REPEATED) {
        r = LLS_PLAN_LOADED;   /* unreachable: the servo's re-send test is the one made before it */
    }
    if (r != LLS_PLAN_LOADED) {
        b->counters.plans_rejected_by[r] += 1u;
        b->counters.plans_rejected += 1u;
        b->transient |= LLS_FAULT_PLAN_REJECTED;
    } else {
        b->counters.plans_loaded += 1u;
    }
    return r;
}

/* Rules, in order: a re-send of the plan held is REPEATED; the validator's verdict
 * (the servo's once it runs; before, against stance 0 and the plan held: STEP_PAST
 * for an older one); a plan that passes is held. */
static lls_plan_result offer_stance(lls_board *b, const lls_stance_plan *plan, double now)
{
    const lls_stance_plan *held = held_stance(b, plan->side);
    lls_plan_result r;
    if (held != NULL && lls_stance_plan_equal(plan, held)) {
        b->counters.plans_repeated += 1u;
        return LLS_PLAN_REPEATED;
    }
    if (b->has_servo) {
        r = lls_servo_load_stance(&b->servo, plan, now);
    } else {
        r = lls_stance_plan_check(plan, 0);
        if (r == LLS_PLAN_LOADED && held != NULL && plan->step_index < held->step_index) {
            r = LLS_PLAN_STEP_PAST;
        }
        if (r == LLS_PLAN_LOADED) {
            b->pending_stance[plan->side] = *plan;
            b->pending_stance_held[plan->side] = 1u;
        }
    }
    return count_verdict(b, r);
}

static lls_plan_result offer_swing(lls_board *b, const lls_swing_plan *plan, double now)
{
    const lls_swing_plan *held = held_swing(b, plan->side);
    lls_plan_result r;
    if (held != NULL && lls_swing_plan_equal(plan, held)) {
        b->counters.plans_repeated += 1u;
        return LLS_PLAN_REPEATED;
    }
    if (b->has_servo) {
        r = lls_servo_load_swing(&b->servo, plan, now);
    } else {
        r = lls_swing_plan_check(plan, 0);
        if (r == LLS_PLAN_LOADED && held != NULL && plan->step_index < held->step_index) {
            r = LLS_PLAN_STEP_PAST;
        }
        if (r == LLS_PLAN_LOADED) {
            b->pending_swing[plan->side] = *plan;
            b->pending_swing_held[plan->side] = 1u;
        }
    }
    return count_verdict(b, r);
}

static void send_plan_ack(lls_board *b, uint16_t seq, uint8_t kind, uint8_t side, int64_t step_index,
                          lls_plan_result result)
{
    lls_message m;
    memset(&m, 0, sizeof m);
    m.type = LLS_MSG_PLAN_ACK;
    m.plan_ack.seq = seq;
    m.plan_ack.kind = kind;
    m.plan_ack.leg = side < LLS_NUM_SIDES ? side : (uint8_t)LLS_ACK_BAD_LEG;
    m.plan_ack.step_index = (uint32_t)step_index;
    m.plan_ack.result = (uint8_t)result;
    queue_frame(b, &m);
}

/* ------------------------------------------------------------------ arming, configuration */
static void clear_streams(lls_board *b)
{
    memset(b->streamed, 0, sizeof b->streamed);
    memset(b->streaming, 0, sizeof b->streaming);
    memset(b->current_mode, 0, sizeof b->current_mode);
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        b->stream_sample_time[i] = 0.0;
        b->stream_at[i] = 0.0;
        b->current_setpoint[i] = 0.0;
    }
}

/* Motors off at once, bench streams ended (the servo keeps sensing). */
static void disarm(lls_board *b, uint16_t reason)
{
    b->armed = 0u;
    b->faults |= reason;
    clear_streams(b);
}

static void arm(lls_board *b, double now)
{
    if (b->armed) {
        return;                    /* a repeated ARM changes nothing */
    }
    if (!b->configured) {
        b->faults |= LLS_FAULT_NOT_CONFIGURED;
        return;
    }
    if (!has_all_plans(b)) {
        b->faults |= LLS_FAULT_NO_PLAN;
        return;
    }
    b->faults = 0u;
    clear_streams(b);
    b->armed = 1u;
    b->last_heartbeat_at = now;
}

static int motors_valid(const lls_config_msg *m)
{
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        const lls_motor_config *c = &m->motors[i];
        const double gear = (double)c->gear_ratio, gain = (double)c->torque_gain, limit = (double)c->current_limit;
        if (!(c->counts_per_rev > 0u && gear > 0.0 && gain > 0.0 && limit >= 0.0 && isfinite(gear + gain + limit))) {
            return 0;
        }
    }
    return 1;
}

static int servo_config_equal(const lls_servo_config *a, const lls_servo_config *b)
{
    return a->l0 == b->l0 && a->l_dev == b->l_dev && a->step_period == b->step_period
           && a->crank.min_reset_time == b->crank.min_reset_time && a->crank.reset_profile == b->crank.reset_profile
           && a->crank.adapt_stance_time == b->crank.adapt_stance_time
           && a->crank.stance_time_weight == b->crank.stance_time_weight
           && a->swing.min_recirculation_time == b->swing.min_recirculation_time
           && a->swing.adapt_stance_time == b->swing.adapt_stance_time
           && a->swing.stance_time_weight == b->swing.stance_time_weight
           && a->debounce_samples == b->debounce_samples;
}

static int config_equal(const lls_config_msg *a, const lls_config_msg *b)
{
    if (a->watchdog_ms != b->watchdog_ms || a->state_decimation != b->state_decimation
        || !servo_config_equal(&a->servo, &b->servo)) {
        return 0;
    }
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        const lls_motor_config *x = &a->motors[i], *y = &b->motors[i];
        if (x->counts_per_rev != y->counts_per_rev || x->gear_ratio != y->gear_ratio
            || x->current_limit != y->current_limit || x->torque_gain != y->torque_gain) {
            return 0;
        }
    }
    return 1;
}

static void configure(lls_board *b, const lls_config_msg *m)
{
    if (b->armed) {
        return;                    /* ignored while armed */
    }
    if (lls_servo_config_check(&m->servo) != LLS_CONFIG_OK || m->state_decimation < 1u
        || m->state_decimation > LLS_BOARD_MAX_DECIMATION || !motors_valid(m)) {
        lls_board_rx_error(b);     /* refused whole */
        return;
    }
    if (b->configured && config_equal(m, &b->config)) {
        return;                    /* a re-send: nothing changes */
    }
    if (b->has_servo) {            /* a new configuration: a new servo at the next ARM, with the plans held */
        for (unsigned side = 0u; side < LLS_NUM_SIDES; ++side) {
            b->pending_stance[side] = *lls_servo_stance_plan(&b->servo, side);
            b->pending_swing[side] = *lls_servo_swing_plan(&b->servo, side);
            b->pending_stance_held[side] = b->pending_swing_held[side] = 1u;
        }
        b->has_servo = 0u;
    }
    b->config = *m;
    b->configured = 1u;
    b->decimation = m->state_decimation;
    if (m->watchdog_ms != 0u) {
        b->watchdog = (double)m->watchdog_ms / 1000.0;
    }
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        const lls_motor_config *c = &m->motors[i];
        b->rad_per_count[i] = 2.0 * LLS_PI / ((double)c->counts_per_rev * (double)c->gear_ratio);
        b->gain[i] = (double)c->torque_gain;
        b->limit[i] = (double)c->current_limit;
    }
}

/* ------------------------------------------------------------------ bench streaming */
static void stream(lls_board *b, unsigned i, double now, uint8_t current_mode)
{
    b->streaming[i] = 1u;
    b->stream_at[i] = now;
    b->current_mode[i] = current_mode;
}

static void bench_impedance(lls_board *b, const lls_impedance_msg *m, uint16_t seq, double now)
{
    double sample_time;
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        if (!(isfinite((double)m->position[i]) && isfinite((double)m->velocity[i]) && isfinite((double)m->effort[i])
              && isfinite((double)m->kp[i]) && isfinite((double)m->kd[i])) || m->kp[i] < 0.0f || m->kd[i] < 0.0f) {
            lls_board_rx_error(b);   /* rejected whole */
            return;
        }
    }
    if (!b->armed) {
        return;                      /* ignored while disarmed */
    }
    sample_time = now - 1e-6 * (double)age_us(board_time_us(b, now), m->sample_time_us);
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        if (m->mask & (1u << i)) {
            b->streamed[i].position = (double)m->position[i];
            b->streamed[i].velocity = (double)m->velocity[i];
            b->streamed[i].effort = (double)m->effort[i];
            b->streamed[i].kp = (double)m->kp[i];
            b->streamed[i].kd = (double)m->kd[i];
            b->stream_sample_time[i] = sample_time;
            stream(b, i, now, 0u);
        }
    }
    b->last_command_seq = seq;
}

static void bench_current(lls_board *b, const lls_current_msg *m, uint16_t seq, double now)
{
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        if (!isfinite((double)m->current[i])) {
            lls_board_rx_error(b);
            return;
        }
    }
    if (!b->armed) {
        return;
    }
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        if (m->mask & (1u << i)) {
            b->current_setpoint[i] = (double)m->current[i];
            stream(b, i, now, 1u);
        }
    }
    b->last_command_seq = seq;
}

/* ------------------------------------------------------------------ host frames */
static void dispatch(lls_board *b, const lls_packet *packet, double now)
{
    const lls_message *msg = &packet->message;
    switch (msg->type) {
    case LLS_MSG_HELLO:
    case LLS_MSG_HEARTBEAT:
    case LLS_MSG_ARM:
    case LLS_MSG_CONFIG:
    case LLS_MSG_IMPEDANCE:
    case LLS_MSG_CURRENT:
    case LLS_MSG_STANCE_PLAN:
    case LLS_MSG_SWING_PLAN:
        break;
    default:
        lls_board_rx_error(b);       /* a board -> host type sent to the board */
        return;
    }
    b->last_rx_seq = packet->seq;
    switch (msg->type) {
    case LLS_MSG_HELLO: {
        lls_message info;
        board_info(b, &info);
        queue_frame(b, &info);
        break;
    }
    case LLS_MSG_HEARTBEAT:
        b->last_heartbeat_at = now;
        break;
    case LLS_MSG_STANCE_PLAN: {
        const lls_plan_result r = offer_stance(b, &msg->stance_plan, now);
        send_plan_ack(b, packet->seq, (uint8_t)LLS_PLAN_KIND_STANCE, msg->stance_plan.side, msg->stance_plan.step_index,
                      r);
        break;
    }
    case LLS_MSG_SWING_PLAN: {
        const lls_plan_result r = offer_swing(b, &msg->swing_plan, now);
        send_plan_ack(b, packet->seq, (uint8_t)LLS_PLAN_KIND_SWING, msg->swing_plan.side, msg->swing_plan.step_index,
                      r);
        break;
    }
    case LLS_MSG_ARM:
        if (msg->arm.action == LLS_ARM_ARM) {
            arm(b, now);
        } else {
            disarm(b, LLS_FAULT_HOST_DISARM);
        }
        break;
    case LLS_MSG_CONFIG:
        configure(b, &msg->config);
        break;
    case LLS_MSG_IMPEDANCE:
        bench_impedance(b, &msg->impedance, packet->seq, now);
        break;
    case LLS_MSG_CURRENT:
        bench_current(b, &msg->current, packet->seq, now);
        break;
    default:
        break;
    }
}

uint32_t lls_board_receive_bytes(lls_board *board, const uint8_t *bytes, size_t length, double now)
{
    uint32_t frames = 0u;
    lls_packet packet;
    for (size_t k = 0u; k < length; ++k) {
        const lls_frame_status status = lls_frame_decoder_push(&board->decoder, bytes[k], &packet);
        if (status == LLS_FRAME_BAD) {
            lls_board_rx_error(board);
        } else if (status == LLS_FRAME_VALID) {
            frames += 1u;
            dispatch(board, &packet, now);
        }
    }
    return frames;
}

/* ------------------------------------------------------------------ 1 kHz loop */
static uint8_t status_bits(const lls_board *b)
{
    uint8_t status = 0u;
    uint8_t streaming = 0u, current_mode = 0u;
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        streaming |= b->streaming[i];
        current_mode |= (uint8_t)(b->streaming[i] && b->current_mode[i]);
    }
    if (b->armed) {
        status |= LLS_STATUS_ARMED;
    }
    if (b->configured) {
        status |= LLS_STATUS_CONFIGURED;
    }
    if (b->has_servo) {
        status |= LLS_STATUS_SERVO;
    }
    if (streaming) {
        status |= LLS_STATUS_STREAMING;
    }
    if (current_mode) {
        status |= LLS_STATUS_CURRENT_MODE;
    }
    return status;
}

/* Currents [A] and torques [N m]: the servo's setpoints, or a channel's bench stream; clipped to the limits. */
static void control_law(lls_board *b, double now, const double q[LLS_NUM_MOTORS], const double qd[LLS_NUM_MOTORS],
                        double current_out[LLS_NUM_MOTORS], double torque_out[LLS_NUM_MOTORS])
{
    uint8_t any_streaming = 0u;
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        any_streaming |= b->streaming[i];
    }
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        double tau = lls_impedance_torque(&b->setpoints[i], q[i], qd[i], 0.0);
        double amps, clipped;
        if (any_streaming) {
            /* A streamed setpoint advanced along its velocity to now (as in protocol v1);
             * a stream silent for stream_timeout leaves its channel free. */
            const double age = clip(now - b->stream_sample_time[i], 0.0, b->params.stream_timeout);
            const int fresh = now - b->stream_at[i] <= b->params.stream_timeout + LLS_TIME_SLACK;
            if (b->streaming[i]) {
                tau = fresh ? lls_impedance_torque(&b->streamed[i], q[i], qd[i], age) : 0.0;
            }
            amps = (b->streaming[i] && b->current_mode[i] && fresh) ? b->current_setpoint[i] : tau / b->gain[i];
        } else {
            amps = tau / b->gain[i];
        }
        clipped = clip(amps, -b->limit[i], b->limit[i]);
        if (clipped != amps) {
            b->transient |= LLS_FAULT_CURRENT_LIMIT;
        }
        current_out[i] = clipped;
        torque_out[i] = clipped * b->gain[i];
    }
}

static void contact_event(const lls_board *b, const lls_leg_event *e, lls_contact_event_msg *out)
{
    memset(out, 0, sizeof *out);
    out->board_time_us = board_time_us(b, e->time);
    out->leg = e->side;
    out->kind = e->kind;
    out->hip_angle = e->hip_angle;
    out->crank_angle = e->crank_angle;
    out->yaw = e->has_yaw ? e->yaw : (double)NAN;
    out->step_index = (uint32_t)e->step_index;
}

static void send_contact_event(lls_board *b, const lls_contact_event_msg *event)
{
    lls_message m;
    memset(&m, 0, sizeof m);
    m.type = LLS_MSG_CONTACT_EVENT;
    m.contact_event = *event;
    queue_frame(b, &m);
}

/* The repeats sent with this STATE, one copy less each; those with none left go. */
static void send_repeats(lls_board *b)
{
    uint32_t kept = 0u;
    for (uint32_t k = 0u; k < b->repeat_count; ++k) {
        lls_board_repeat *r = &b->repeats[k];
        send_contact_event(b, &r->event);
        r->copies_left -= 1u;
        if (r->copies_left > 0u) {
            b->repeats[kept++] = *r;
        }
    }
    b->repeat_count = kept;
}

static void add_repeat(lls_board *b, const lls_contact_event_msg *event)
{
    if (b->repeat_count == LLS_BOARD_MAX_REPEATS) {   /* full: the oldest one's repeats go */
        for (uint32_t k = 1u; k < LLS_BOARD_MAX_REPEATS; ++k) {
            b->repeats[k - 1u] = b->repeats[k];
        }
        b->repeat_count -= 1u;
        b->counters.event_repeats_dropped += 1u;
    }
    b->repeats[b->repeat_count].event = *event;
    b->repeats[b->repeat_count].copies_left = b->params.event_repeats;
    b->repeat_count += 1u;
}

static void send_state(lls_board *b, double now, const int32_t counts[LLS_NUM_MOTORS],
                       const double rate[LLS_NUM_MOTORS], const double amps[LLS_NUM_MOTORS],
                       const uint8_t switches[LLS_NUM_SIDES], uint8_t status)
{
    lls_message m;
    lls_state_msg *s = &m.state;
    memset(&m, 0, sizeof m);
    m.type = LLS_MSG_STATE;
    s->board_time_us = board_time_us(b, now);
    s->last_command_seq = b->last_command_seq;
    s->last_rx_seq = b->last_rx_seq;
    s->faults = (uint16_t)(b->faults | b->transient);
    s->status = status;
    if (b->has_servo) {
        s->contacts = (uint8_t)(lls_servo_contact(&b->servo, LLS_LEFT) | (lls_servo_contact(&b->servo, LLS_RIGHT) << 1));
        s->step_index = (uint32_t)lls_servo_step_index(&b->servo);
        s->plans_late = (uint16_t)(lls_servo_get_counters(&b->servo)->stance_plans_late
                                   + lls_servo_get_counters(&b->servo)->swing_plans_late);
    } else {
        s->contacts = (uint8_t)(switches[LLS_LEFT] | (switches[LLS_RIGHT] << 1));
    }
    s->rx_bad_frames = (uint16_t)b->counters.rx_bad_frames;
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        s->counts[i] = counts[i];
        s->rate[i] = (float)rate[i];
        s->current[i] = (float)amps[i];
    }
    s->plans_loaded = (uint16_t)b->counters.plans_loaded;
    s->plans_rejected = (uint16_t)b->counters.plans_rejected;
    s->yaw_rate = (float)b->yaw_rate;
    queue_frame(b, &m);
}

void lls_board_control(lls_board *board, double now, const int32_t counts[LLS_NUM_MOTORS],
                       const uint8_t contacts[LLS_NUM_SIDES], uint8_t has_gyro, double yaw_rate,
                       double current_out[LLS_NUM_MOTORS], double torque_out[LLS_NUM_MOTORS])
{
    lls_board *b = board;
    double rate[LLS_NUM_MOTORS], q[LLS_NUM_MOTORS], qd[LLS_NUM_MOTORS];
    double amps[LLS_NUM_MOTORS] = {0.0, 0.0, 0.0, 0.0}, torque[LLS_NUM_MOTORS] = {0.0, 0.0, 0.0, 0.0};
    uint8_t switches[LLS_NUM_SIDES];
    lls_leg_event events[LLS_NUM_SIDES];
    lls_contact_event_msg fresh[LLS_NUM_SIDES];
    uint32_t n_events = 0u;
    uint8_t status;

    /* Encoders: counts -> q [rad]; rates by differencing over the period (zero on the first sample). */
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        const int64_t last = b->has_last_counts ? (int64_t)b->last_counts[i] : (int64_t)counts[i];
        rate[i] = (double)((int64_t)counts[i] - last) / b->params.control_dt;
        q[i] = (double)counts[i] * b->rad_per_count[i];
        qd[i] = rate[i] * b->rad_per_count[i];
        b->last_counts[i] = counts[i];
    }
    b->has_last_counts = 1u;
    for (unsigned s = 0u; s < LLS_NUM_SIDES; ++s) {
        switches[s] = (uint8_t)(contacts[s] != 0u);
    }
    b->yaw_rate = has_gyro ? yaw_rate : (double)NAN;

    if (b->armed && now - b->last_heartbeat_at > b->watchdog + LLS_TIME_SLACK) {
        disarm(b, LLS_FAULT_WATCHDOG);
    }
    if (b->armed && !b->has_servo) {
        /* The first ARM after a CONFIG: the servo from this period's sample and the held plans
         * (all held, and each validated against stance 0 when it came: the init cannot refuse them). */
        lls_servo_input start;
        memset(&start, 0, sizeof start);
        start.time = now;
        for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
            start.position[i] = q[i];
        }
        for (unsigned s = 0u; s < LLS_NUM_SIDES; ++s) {
            start.contact[s] = switches[s];
        }
        start.has_yaw_rate = has_gyro;
        start.yaw_rate = yaw_rate;
        if (lls_servo_init(&b->servo, &b->config.servo, &start, b->pending_stance, b->pending_swing)
            == LLS_PLAN_LOADED) {
            b->has_servo = 1u;
            memset(b->pending_stance_held, 0, sizeof b->pending_stance_held);
            memset(b->pending_swing_held, 0, sizeof b->pending_swing_held);
        } else {
            disarm(b, LLS_FAULT_NO_PLAN);   /* defensive: never happens (see above) */
        }
    }
    if (b->has_servo) {
        lls_servo_input in;
        memset(&in, 0, sizeof in);
        in.time = now;
        for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
            in.position[i] = q[i];
        }
        for (unsigned s = 0u; s < LLS_NUM_SIDES; ++s) {
            in.contact[s] = switches[s];
        }
        in.has_yaw_rate = has_gyro;
        in.yaw_rate = yaw_rate;
        n_events = lls_servo_sense(&b->servo, &in, events);
        lls_servo_command(&b->servo, now, b->setpoints);
    }
    if (b->armed) {
        control_law(b, now, q, qd, amps, torque);
    }

    /* The frames: each event at once, then (if due) the repeats and the STATE. */
    for (uint32_t k = 0u; k < n_events; ++k) {
        contact_event(b, &events[k], &fresh[k]);
        send_contact_event(b, &fresh[k]);
    }
    status = status_bits(b);
    if (b->periods % b->decimation == 0u || !b->status_sent_valid || status != b->status_sent) {
        send_repeats(b);
        send_state(b, now, counts, rate, amps, switches, status);
        b->status_sent = status;
        b->status_sent_valid = 1u;
        b->transient = 0u;
    }
    if (b->params.event_repeats > 0u) {
        for (uint32_t k = 0u; k < n_events; ++k) {
            add_repeat(b, &fresh[k]);
        }
    }
    b->periods += 1u;
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        if (current_out != NULL) {
            current_out[i] = amps[i];
        }
        if (torque_out != NULL) {
            torque_out[i] = torque[i];
        }
    }
}

/* ------------------------------------------------------------------ TX drain */
size_t lls_board_tx_pending(const lls_board *board)
{
    return board->tx_count;
}

size_t lls_board_tx_peek(const lls_board *board, const uint8_t **data)
{
    const size_t run = LLS_BOARD_TX_CAPACITY - board->tx_head;
    *data = &board->tx[board->tx_head];
    return board->tx_count < run ? board->tx_count : run;
}

void lls_board_tx_consume(lls_board *board, size_t length)
{
    const size_t n = length < board->tx_count ? length : board->tx_count;
    board->tx_head = (uint32_t)((board->tx_head + n) % LLS_BOARD_TX_CAPACITY);
    board->tx_count -= (uint32_t)n;
}

size_t lls_board_tx_take(lls_board *board, uint8_t *out, size_t capacity)
{
    size_t taken = 0u;
    for (unsigned part = 0u; part < 2u && taken < capacity; ++part) {   /* the ring's two runs */
        const uint8_t *data;
        size_t n = lls_board_tx_peek(board, &data);
        if (n == 0u) {
            break;
        }
        if (n > capacity - taken) {
            n = capacity - taken;
        }
        memcpy(out + taken, data, n);
        lls_board_tx_consume(board, n);
        taken += n;
    }
    return taken;
}

/* ------------------------------------------------------------------ views */
void lls_board_get_counters(const lls_board *board, lls_board_counters *out)
{
    *out = board->counters;
    out->rx_bytes = board->decoder.bytes;
    out->rx_frames = board->decoder.frames;
    for (unsigned k = 0u; k < (unsigned)LLS_BAD_CAUSE_COUNT; ++k) {
        out->rx_bad_cause[k] = board->decoder.bad[k];
    }
    if (board->has_servo) {
        const lls_servo_counters *c = lls_servo_get_counters(&board->servo);
        out->stance_plans_late = c->stance_plans_late;
        out->swing_plans_late = c->swing_plans_late;
    } else {
        out->stance_plans_late = out->swing_plans_late = 0u;
    }
}

void lls_board_get_status(const lls_board *board, lls_board_status *out)
{
    const lls_board *b = board;
    memset(out, 0, sizeof *out);
    out->armed = b->armed;
    out->configured = b->configured;
    out->servo_running = b->has_servo;
    out->status = status_bits(b);
    out->faults = b->faults;
    out->transient = b->transient;
    for (unsigned i = 0u; i < LLS_NUM_MOTORS; ++i) {
        out->streaming |= (uint8_t)(b->streaming[i] << i);
        out->current_mode |= (uint8_t)((b->streaming[i] && b->current_mode[i]) << i);
    }
    out->last_command_seq = b->last_command_seq;
    out->last_rx_seq = b->last_rx_seq;
    out->tx_seq = b->tx_seq;
    out->boot_count = b->boot_count;
    out->state_decimation = b->decimation;
    out->tx_pending = b->tx_count;
    out->event_repeats_pending = b->repeat_count;
    out->watchdog = b->watchdog;
    out->boot_time = b->boot_time;
    out->last_heartbeat_at = b->last_heartbeat_at;
    out->periods = b->periods;
    out->step_index = b->has_servo ? lls_servo_step_index(&b->servo) : 0;
}

int lls_board_held_stance_plan(const lls_board *board, unsigned side, lls_stance_plan *out)
{
    const lls_stance_plan *p = side < LLS_NUM_SIDES ? held_stance(board, (uint8_t)side) : NULL;
    if (p == NULL) {
        return 0;
    }
    *out = *p;
    return 1;
}

int lls_board_held_swing_plan(const lls_board *board, unsigned side, lls_swing_plan *out)
{
    const lls_swing_plan *p = side < LLS_NUM_SIDES ? held_swing(board, (uint8_t)side) : NULL;
    if (p == NULL) {
        return 0;
    }
    *out = *p;
    return 1;
}

const lls_servo *lls_board_servo(const lls_board *board)
{
    return board->has_servo ? &board->servo : NULL;
}

const lls_config_msg *lls_board_config(const lls_board *board)
{
    return board->configured ? &board->config : NULL;
}
