/* The processor-in-the-loop frames (pil_frames.h): plain C, no hardware. */
#include "pil_frames.h"

#include <string.h>

#include "lls_fw/cobs.h"
#include "lls_fw/crc32.h"

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

/* Doubles as their IEEE 754 bits, little-endian (both ends are little-endian
 * machines, but the bytes are put explicitly, as the protocol's are). */
static void put_f64(uint8_t *p, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    put_u32(p, (uint32_t)bits);
    put_u32(p + 4, (uint32_t)(bits >> 32));
}

static double get_f64(const uint8_t *p)
{
    uint64_t bits = (uint64_t)get_u32(p) | ((uint64_t)get_u32(p + 4) << 32);
    double v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

/* body[0 .. length) + its CRC, COBS-encoded, then the delimiter. */
static size_t encode(uint8_t *body, size_t length, uint8_t *out, size_t capacity)
{
    size_t n = 0u;
    put_u32(body + length, lls_crc32(body, length));
    if (capacity < 1u || lls_cobs_encode(body, length + 4u, out, capacity - 1u, &n) != LLS_COBS_OK) {
        return 0u;
    }
    out[n] = 0x00u;
    return n + 1u;
}

size_t lls_pil_encode_actuator(const lls_pil_actuator *a, uint8_t *out, size_t capacity)
{
    uint8_t body[LLS_PIL_ACTUATOR_BODY + 4u];
    body[0] = LLS_PIL_KIND_ACTUATOR;
    body[1] = a->enabled ? LLS_PIL_ACTUATOR_ENABLED : 0u;
    put_u32(body + 2, a->seq);
    put_u32(body + 6, a->bad_frames);
    for (uint32_t i = 0u; i < LLS_PIL_NUM_MOTORS; ++i) {
        put_f64(body + 10u + 8u * i, a->current[i]);
    }
    return encode(body, LLS_PIL_ACTUATOR_BODY, out, capacity);
}

size_t lls_pil_encode_sensor(const lls_pil_sensor *s, uint8_t *out, size_t capacity)
{
    uint8_t body[LLS_PIL_SENSOR_BODY + 4u];
    body[0] = LLS_PIL_KIND_SENSOR;
    body[1] = (uint8_t)((s->closed[0] ? LLS_PIL_SENSOR_LEFT_CLOSED : 0u) |
                        (s->closed[1] ? LLS_PIL_SENSOR_RIGHT_CLOSED : 0u) |
                        (s->gyro_valid ? LLS_PIL_SENSOR_GYRO_VALID : 0u));
    put_u32(body + 2, s->seq);
    put_u32(body + 6, s->clock);
    for (uint32_t i = 0u; i < LLS_PIL_NUM_MOTORS; ++i) {
        put_u32(body + 10u + 4u * i, (uint32_t)s->counts[i]);
    }
    put_f64(body + 26, s->gyro_valid ? s->yaw_rate : 0.0);
    return encode(body, LLS_PIL_SENSOR_BODY, out, capacity);
}

void lls_pil_decoder_init(lls_pil_decoder *decoder)
{
    memset(decoder, 0, sizeof *decoder);
}

/* A chunk between two delimiters: a SENSOR frame, or bad. */
static lls_pil_status finish(lls_pil_decoder *d, lls_pil_sensor *out)
{
    uint8_t raw[LLS_PIL_MAX_ENCODED];
    size_t n = 0u;
    if (lls_cobs_decode(d->buffer, d->length, raw, sizeof raw, &n) != LLS_COBS_OK ||
        n != LLS_PIL_SENSOR_BODY + 4u || raw[0] != LLS_PIL_KIND_SENSOR ||
        get_u32(raw + LLS_PIL_SENSOR_BODY) != lls_crc32(raw, LLS_PIL_SENSOR_BODY)) {
        d->bad_frames = d->bad_frames + 1u;
        return LLS_PIL_BAD;
    }
    out->closed[0] = (raw[1] & LLS_PIL_SENSOR_LEFT_CLOSED) ? 1u : 0u;
    out->closed[1] = (raw[1] & LLS_PIL_SENSOR_RIGHT_CLOSED) ? 1u : 0u;
    out->gyro_valid = (raw[1] & LLS_PIL_SENSOR_GYRO_VALID) ? 1u : 0u;
    out->seq = get_u32(raw + 2);
    out->clock = get_u32(raw + 6);
    for (uint32_t i = 0u; i < LLS_PIL_NUM_MOTORS; ++i) {
        out->counts[i] = (int32_t)get_u32(raw + 10u + 4u * i);
    }
    out->yaw_rate = get_f64(raw + 26);
    d->frames = d->frames + 1u;
    return LLS_PIL_VALID;
}

lls_pil_status lls_pil_decoder_push(lls_pil_decoder *d, uint8_t byte, lls_pil_sensor *out)
{
    if (byte == 0x00u) {
        lls_pil_status status = LLS_PIL_NONE;
        if (d->discarding) {
            d->bad_frames = d->bad_frames + 1u;
            status = LLS_PIL_BAD;
        } else if (d->length != 0u) {
            status = finish(d, out);
        }
        d->length = 0u;
        d->discarding = 0u;
        return status;
    }
    if (d->discarding) {
        return LLS_PIL_NONE;
    }
    if (d->length >= sizeof d->buffer) {
        d->discarding = 1u;   /* longer than any frame: bad, skipped to the next delimiter */
        d->length = 0u;
        return LLS_PIL_NONE;
    }
    d->buffer[d->length] = byte;
    d->length = (uint8_t)(d->length + 1u);
    return LLS_PIL_NONE;
}
