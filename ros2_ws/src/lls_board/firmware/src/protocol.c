/* The protocol v4 body codec (see protocol.h): explicit little-endian field
 * writers and readers over a byte cursor, one packer and one parser per type,
 * in the field order of docs/serial_protocol.md's tables. */
#include "lls_fw/protocol.h"

#include <limits.h>
#include <string.h>

_Static_assert(CHAR_BIT == 8, "8-bit bytes");
_Static_assert(sizeof(float) == 4, "float is IEEE 754 binary32");
_Static_assert(sizeof(double) == 8, "double is IEEE 754 binary64");

/* ---- little-endian cursor (the caller guarantees the room: sizes are checked first) ---- */
typedef struct {
    uint8_t *p;
    size_t n;
} lls_writer;

typedef struct {
    const uint8_t *p;
    size_t n;
} lls_reader;

static void put_u8(lls_writer *w, uint8_t v)
{
    w->p[w->n++] = v;
}

static void put_u16(lls_writer *w, uint16_t v)
{
    put_u8(w, (uint8_t)(v & 0xFFu));
    put_u8(w, (uint8_t)(v >> 8));
}

static void put_u32(lls_writer *w, uint32_t v)
{
    for (unsigned k = 0; k < 4u; ++k) {
        put_u8(w, (uint8_t)((v >> (8u * k)) & 0xFFu));
    }
}

static void put_u64(lls_writer *w, uint64_t v)
{
    for (unsigned k = 0; k < 8u; ++k) {
        put_u8(w, (uint8_t)((v >> (8u * k)) & 0xFFu));
    }
}

static void put_i32(lls_writer *w, int32_t v)
{
    uint32_t bits;
    memcpy(&bits, &v, sizeof bits);
    put_u32(w, bits);
}

static void put_f32(lls_writer *w, float v)
{
    uint32_t bits;
    memcpy(&bits, &v, sizeof bits);
    put_u32(w, bits);
}

static void put_f64(lls_writer *w, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    put_u64(w, bits);
}

static uint8_t get_u8(lls_reader *r)
{
    return r->p[r->n++];
}

static uint16_t get_u16(lls_reader *r)
{
    const uint16_t lo = get_u8(r);
    const uint16_t hi = get_u8(r);
    return (uint16_t)(lo | (uint16_t)(hi << 8));
}

static uint32_t get_u32(lls_reader *r)
{
    uint32_t v = 0u;
    for (unsigned k = 0; k < 4u; ++k) {
        v |= (uint32_t)get_u8(r) << (8u * k);
    }
    return v;
}

static uint64_t get_u64(lls_reader *r)
{
    uint64_t v = 0u;
    for (unsigned k = 0; k < 8u; ++k) {
        v |= (uint64_t)get_u8(r) << (8u * k);
    }
    return v;
}

static int32_t get_i32(lls_reader *r)
{
    const uint32_t bits = get_u32(r);
    int32_t v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

static float get_f32(lls_reader *r)
{
    const uint32_t bits = get_u32(r);
    float v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

static double get_f64(lls_reader *r)
{
    const uint64_t bits = get_u64(r);
    double v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

/* ---- sizes ---- */
size_t lls_payload_size(uint8_t type)
{
    switch (type) {
    case LLS_MSG_HELLO: return LLS_PAYLOAD_HELLO;
    case LLS_MSG_HEARTBEAT: return LLS_PAYLOAD_HEARTBEAT;
    case LLS_MSG_ARM: return LLS_PAYLOAD_ARM;
    case LLS_MSG_CONFIG: return LLS_PAYLOAD_CONFIG;
    case LLS_MSG_IMPEDANCE: return LLS_PAYLOAD_IMPEDANCE;
    case LLS_MSG_CURRENT: return LLS_PAYLOAD_CURRENT;
    case LLS_MSG_STANCE_PLAN: return LLS_PAYLOAD_STANCE_PLAN;
    case LLS_MSG_SWING_PLAN: return LLS_PAYLOAD_SWING_PLAN;
    case LLS_MSG_STATE: return LLS_PAYLOAD_STATE;
    case LLS_MSG_BOARD_INFO: return LLS_PAYLOAD_BOARD_INFO;
    case LLS_MSG_CONTACT_EVENT: return LLS_PAYLOAD_CONTACT_EVENT;
    case LLS_MSG_PLAN_ACK: return LLS_PAYLOAD_PLAN_ACK;
    default: return 0u;
    }
}

/* ---- packers ---- */
static void pack_config(lls_writer *w, const lls_config_msg *m)
{
    put_u16(w, m->watchdog_ms);
    put_u16(w, m->state_decimation);
    for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
        put_u32(w, m->motors[i].counts_per_rev);
        put_f32(w, m->motors[i].gear_ratio);
        put_f32(w, m->motors[i].current_limit);
        put_f32(w, m->motors[i].torque_gain);
    }
    const lls_servo_config *s = &m->servo;
    put_f64(w, s->l0);
    put_f64(w, s->l_dev);
    put_f64(w, s->step_period);
    put_f64(w, s->crank.min_reset_time);
    put_f64(w, s->crank.stance_time_weight);
    put_f64(w, s->swing.min_recirculation_time);
    put_f64(w, s->swing.stance_time_weight);
    put_u8(w, (uint8_t)(s->debounce_samples > 0xFFu ? 0xFFu : s->debounce_samples));
    uint8_t flags = 0u;
    if (s->crank.adapt_stance_time) {
        flags |= LLS_CRANK_ADAPT_STANCE_TIME;
    }
    if (s->swing.adapt_stance_time) {
        flags |= LLS_SWING_ADAPT_STANCE_TIME;
    }
    if (s->crank.reset_profile == LLS_RESET_HERMITE) {
        flags |= LLS_CRANK_RESET_HERMITE;
    }
    put_u8(w, flags);
}

static void pack_impedance(lls_writer *w, const lls_impedance_msg *m)
{
    put_u8(w, (uint8_t)(m->mask & LLS_ALL_MOTORS));
    put_u32(w, m->sample_time_us);
    for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
        put_f32(w, m->position[i]);
        put_f32(w, m->velocity[i]);
        put_f32(w, m->effort[i]);
        put_f32(w, m->kp[i]);
        put_f32(w, m->kd[i]);
    }
}

static void pack_current(lls_writer *w, const lls_current_msg *m)
{
    put_u8(w, (uint8_t)(m->mask & LLS_ALL_MOTORS));
    for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
        put_f32(w, m->current[i]);
    }
}

static void pack_stance_plan(lls_writer *w, const lls_stance_plan *p)
{
    put_u8(w, p->side);
    put_u32(w, (uint32_t)((uint64_t)p->step_index & 0xFFFFFFFFu));
    put_f64(w, p->omega);
    put_f64(w, p->crank_phase_td);
    put_f64(w, p->kp);
    put_f64(w, p->kd);
    put_f64(w, p->reset_fraction);
    put_f64(w, p->yaw_kp);
    put_f64(w, p->yaw_kd);
    put_f64(w, p->yaw_td);
    put_f64(w, p->yaw_rate_td);
    put_f64(w, p->stance_time);
    put_f64(w, p->course);
}

static void pack_swing_plan(lls_writer *w, const lls_swing_plan *p)
{
    put_u8(w, p->side);
    put_u32(w, (uint32_t)((uint64_t)p->step_index & 0xFFFFFFFFu));
    put_f64(w, p->hip_target);
    put_f64(w, p->kp);
    put_f64(w, p->kd);
    put_f64(w, p->inertia_feedforward);
    put_f64(w, p->recirculation_fraction);
}

static void pack_state(lls_writer *w, const lls_state_msg *m)
{
    put_u64(w, m->board_time_us);
    put_u16(w, m->last_command_seq);
    put_u16(w, m->last_rx_seq);
    put_u16(w, m->faults);
    put_u8(w, m->status);
    put_u8(w, m->contacts);
    put_u16(w, m->rx_bad_frames);
    for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
        put_i32(w, m->counts[i]);
        put_f32(w, m->rate[i]);
        put_f32(w, m->current[i]);
    }
    put_u32(w, m->step_index);
    put_u16(w, m->plans_loaded);
    put_u16(w, m->plans_rejected);
    put_u16(w, m->plans_late);
    put_f32(w, m->yaw_rate);
}

static void pack_board_info(lls_writer *w, const lls_board_info_msg *m)
{
    put_u16(w, m->firmware_version);
    put_u8(w, m->motor_count);
    put_u8(w, m->board_id);
    put_u16(w, m->watchdog_ms);
    put_u32(w, m->boot_count);
}

static void pack_contact_event(lls_writer *w, const lls_contact_event_msg *m)
{
    put_u64(w, m->board_time_us);
    put_u8(w, m->leg);
    put_u8(w, m->kind);
    put_f64(w, m->hip_angle);
    put_f64(w, m->crank_angle);
    put_f64(w, m->yaw);
    put_u32(w, m->step_index);
}

static void pack_plan_ack(lls_writer *w, const lls_plan_ack_msg *m)
{
    put_u16(w, m->seq);
    put_u8(w, m->kind);
    put_u8(w, m->leg);
    put_u32(w, m->step_index);
    put_u8(w, m->result);
}

size_t lls_pack_payload(const lls_message *message, uint8_t *out, size_t capacity)
{
    const size_t size = lls_payload_size(message->type);
    if (size == 0u || capacity < size) {
        return 0u;
    }
    lls_writer w = {out, 0u};
    switch (message->type) {
    case LLS_MSG_HELLO: put_u32(&w, message->hello.host_time_us); break;
    case LLS_MSG_HEARTBEAT: put_u32(&w, message->heartbeat.host_time_us); break;
    case LLS_MSG_ARM: put_u8(&w, message->arm.action); break;
    case LLS_MSG_CONFIG: pack_config(&w, &message->config); break;
    case LLS_MSG_IMPEDANCE: pack_impedance(&w, &message->impedance); break;
    case LLS_MSG_CURRENT: pack_current(&w, &message->current); break;
    case LLS_MSG_STANCE_PLAN: pack_stance_plan(&w, &message->stance_plan); break;
    case LLS_MSG_SWING_PLAN: pack_swing_plan(&w, &message->swing_plan); break;
    case LLS_MSG_STATE: pack_state(&w, &message->state); break;
    case LLS_MSG_BOARD_INFO: pack_board_info(&w, &message->board_info); break;
    case LLS_MSG_CONTACT_EVENT: pack_contact_event(&w, &message->contact_event); break;
    case LLS_MSG_PLAN_ACK: pack_plan_ack(&w, &message->plan_ack); break;
    default: return 0u;
    }
    return w.n == size ? size : 0u;   /* always equal: each packer writes its type's size */
}

size_t lls_pack_body_version(const lls_message *message, uint16_t seq, uint8_t version, uint8_t *out,
                             size_t capacity)
{
    if (capacity < LLS_HEADER_SIZE) {
        return 0u;
    }
    const size_t size = lls_pack_payload(message, out + LLS_HEADER_SIZE, capacity - LLS_HEADER_SIZE);
    if (size == 0u) {
        return 0u;
    }
    lls_writer w = {out, 0u};
    put_u8(&w, version);
    put_u8(&w, message->type);
    put_u16(&w, seq);
    return LLS_HEADER_SIZE + size;
}

size_t lls_pack_body(const lls_message *message, uint16_t seq, uint8_t *out, size_t capacity)
{
    return lls_pack_body_version(message, seq, LLS_PROTOCOL_VERSION, out, capacity);
}

/* ---- parsers (the payload has its type's size) ---- */
static void parse_config(lls_reader *r, lls_config_msg *m)
{
    m->watchdog_ms = get_u16(r);
    m->state_decimation = get_u16(r);
    for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
        m->motors[i].counts_per_rev = get_u32(r);
        m->motors[i].gear_ratio = get_f32(r);
        m->motors[i].current_limit = get_f32(r);
        m->motors[i].torque_gain = get_f32(r);
    }
    lls_servo_config *s = &m->servo;
    s->l0 = get_f64(r);
    s->l_dev = get_f64(r);
    s->step_period = get_f64(r);
    s->crank.min_reset_time = get_f64(r);
    s->crank.stance_time_weight = get_f64(r);
    s->swing.min_recirculation_time = get_f64(r);
    s->swing.stance_time_weight = get_f64(r);
    s->debounce_samples = get_u8(r);
    const uint8_t flags = get_u8(r);
    s->crank.adapt_stance_time = (flags & LLS_CRANK_ADAPT_STANCE_TIME) ? 1u : 0u;
    s->swing.adapt_stance_time = (flags & LLS_SWING_ADAPT_STANCE_TIME) ? 1u : 0u;
    s->crank.reset_profile = (flags & LLS_CRANK_RESET_HERMITE) ? LLS_RESET_HERMITE : LLS_RESET_RAMP_HOLD;
}

static void parse_impedance(lls_reader *r, lls_impedance_msg *m)
{
    m->mask = get_u8(r);
    m->sample_time_us = get_u32(r);
    for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
        m->position[i] = get_f32(r);
        m->velocity[i] = get_f32(r);
        m->effort[i] = get_f32(r);
        m->kp[i] = get_f32(r);
        m->kd[i] = get_f32(r);
    }
}

static void parse_current(lls_reader *r, lls_current_msg *m)
{
    m->mask = get_u8(r);
    for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
        m->current[i] = get_f32(r);
    }
}

static void parse_stance_plan(lls_reader *r, lls_stance_plan *p)
{
    p->side = get_u8(r);
    p->step_index = (int64_t)get_u32(r);
    p->omega = get_f64(r);
    p->crank_phase_td = get_f64(r);
    p->kp = get_f64(r);
    p->kd = get_f64(r);
    p->reset_fraction = get_f64(r);
    p->yaw_kp = get_f64(r);
    p->yaw_kd = get_f64(r);
    p->yaw_td = get_f64(r);
    p->yaw_rate_td = get_f64(r);
    p->stance_time = get_f64(r);
    p->course = get_f64(r);
}

static void parse_swing_plan(lls_reader *r, lls_swing_plan *p)
{
    p->side = get_u8(r);
    p->step_index = (int64_t)get_u32(r);
    p->hip_target = get_f64(r);
    p->kp = get_f64(r);
    p->kd = get_f64(r);
    p->inertia_feedforward = get_f64(r);
    p->recirculation_fraction = get_f64(r);
}

static void parse_state(lls_reader *r, lls_state_msg *m)
{
    m->board_time_us = get_u64(r);
    m->last_command_seq = get_u16(r);
    m->last_rx_seq = get_u16(r);
    m->faults = get_u16(r);
    m->status = get_u8(r);
    m->contacts = get_u8(r);
    m->rx_bad_frames = get_u16(r);
    for (unsigned i = 0; i < LLS_NUM_MOTORS; ++i) {
        m->counts[i] = get_i32(r);
        m->rate[i] = get_f32(r);
        m->current[i] = get_f32(r);
    }
    m->step_index = get_u32(r);
    m->plans_loaded = get_u16(r);
    m->plans_rejected = get_u16(r);
    m->plans_late = get_u16(r);
    m->yaw_rate = get_f32(r);
}

static void parse_board_info(lls_reader *r, lls_board_info_msg *m)
{
    m->firmware_version = get_u16(r);
    m->motor_count = get_u8(r);
    m->board_id = get_u8(r);
    m->watchdog_ms = get_u16(r);
    m->boot_count = get_u32(r);
}

static void parse_contact_event(lls_reader *r, lls_contact_event_msg *m)
{
    m->board_time_us = get_u64(r);
    m->leg = get_u8(r);
    m->kind = get_u8(r);
    m->hip_angle = get_f64(r);
    m->crank_angle = get_f64(r);
    m->yaw = get_f64(r);
    m->step_index = get_u32(r);
}

static void parse_plan_ack(lls_reader *r, lls_plan_ack_msg *m)
{
    m->seq = get_u16(r);
    m->kind = get_u8(r);
    m->leg = get_u8(r);
    m->step_index = get_u32(r);
    m->result = get_u8(r);
}

lls_parse_result lls_parse_body(const uint8_t *body, size_t length, uint8_t expected_version, lls_packet *out)
{
    memset(out, 0, sizeof *out);
    if (length < LLS_HEADER_SIZE) {
        return LLS_PARSE_SHORT;
    }
    lls_reader r = {body, 0u};
    out->version = get_u8(&r);
    out->message.type = get_u8(&r);
    out->seq = get_u16(&r);
    if (out->version != expected_version) {
        return LLS_PARSE_VERSION;
    }
    const size_t size = lls_payload_size(out->message.type);
    if (size == 0u) {
        return LLS_PARSE_TYPE;
    }
    if (length - LLS_HEADER_SIZE != size) {
        return LLS_PARSE_LENGTH;
    }
    lls_message *m = &out->message;
    switch (m->type) {
    case LLS_MSG_HELLO: m->hello.host_time_us = get_u32(&r); break;
    case LLS_MSG_HEARTBEAT: m->heartbeat.host_time_us = get_u32(&r); break;
    case LLS_MSG_ARM: m->arm.action = get_u8(&r); break;
    case LLS_MSG_CONFIG: parse_config(&r, &m->config); break;
    case LLS_MSG_IMPEDANCE: parse_impedance(&r, &m->impedance); break;
    case LLS_MSG_CURRENT: parse_current(&r, &m->current); break;
    case LLS_MSG_STANCE_PLAN: parse_stance_plan(&r, &m->stance_plan); break;
    case LLS_MSG_SWING_PLAN: parse_swing_plan(&r, &m->swing_plan); break;
    case LLS_MSG_STATE: parse_state(&r, &m->state); break;
    case LLS_MSG_BOARD_INFO: parse_board_info(&r, &m->board_info); break;
    case LLS_MSG_CONTACT_EVENT: parse_contact_event(&r, &m->contact_event); break;
    case LLS_MSG_PLAN_ACK: parse_plan_ack(&r, &m->plan_ack); break;
    default: return LLS_PARSE_TYPE;   /* unreachable: lls_payload_size knows the same types */
    }
    return LLS_PARSE_OK;
}
