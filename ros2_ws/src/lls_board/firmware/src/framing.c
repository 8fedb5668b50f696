/* Frame encoder and byte-at-a-time stream decoder (see framing.h). */
#include "lls_fw/framing.h"

#include <string.h>

#include "lls_fw/cobs.h"
#include "lls_fw/crc32.h"

size_t lls_frame_encode_body(const uint8_t *body, size_t length, uint8_t *out, size_t capacity)
{
    if (length > LLS_FRAME_MAX_BODY || capacity < 2u) {
        return 0u;
    }
    uint8_t raw[LLS_FRAME_MAX_RAW];
    if (length > 0u) {
        memcpy(raw, body, length);
    }
    const uint32_t crc = lls_crc32(body, length);
    for (unsigned k = 0; k < LLS_FRAME_CRC_SIZE; ++k) {
        raw[length + k] = (uint8_t)((crc >> (8u * k)) & 0xFFu);
    }
    size_t encoded = 0u;
    if (lls_cobs_encode(raw, length + LLS_FRAME_CRC_SIZE, out + 1, capacity - 2u, &encoded) != LLS_COBS_OK) {
        return 0u;
    }
    out[0] = LLS_FRAME_DELIMITER;
    out[1u + encoded] = LLS_FRAME_DELIMITER;
    return encoded + 2u;
}

size_t lls_frame_encode_version(const lls_message *message, uint16_t seq, uint8_t version, uint8_t *out,
                                size_t capacity)
{
    uint8_t body[LLS_MAX_BODY];
    const size_t length = lls_pack_body_version(message, seq, version, body, sizeof body);
    return length == 0u ? 0u : lls_frame_encode_body(body, length, out, capacity);
}

size_t lls_frame_encode(const lls_message *message, uint16_t seq, uint8_t *out, size_t capacity)
{
    return lls_frame_encode_version(message, seq, LLS_PROTOCOL_VERSION, out, capacity);
}

void lls_frame_decoder_init(lls_frame_decoder *decoder, uint8_t version)
{
    memset(decoder, 0, sizeof *decoder);
    decoder->version = version;
}

void lls_frame_decoder_reset(lls_frame_decoder *decoder)
{
    decoder->length = 0u;
    decoder->discarding = 0u;
}

static lls_frame_status bad(lls_frame_decoder *d, lls_bad_cause cause)
{
    d->bad[cause] += 1u;
    d->last_cause = (uint8_t)cause;
    return LLS_FRAME_BAD;
}

/* The checks of framing.FrameDecoder._decode on the non-empty chunk buffer[0 .. length),
 * decoded into body (a scratch buffer until the frame is found valid). */
static lls_frame_status decode_chunk(lls_frame_decoder *d, lls_packet *packet)
{
    uint8_t *raw = d->body;
    size_t n = 0u;
    d->body_length = 0u;
    if (lls_cobs_decode(d->buffer, d->length, raw, sizeof d->body, &n) != LLS_COBS_OK) {
        return bad(d, LLS_BAD_COBS);
    }
    if (n < LLS_HEADER_SIZE + LLS_FRAME_CRC_SIZE) {
        return bad(d, LLS_BAD_SHORT);
    }
    const size_t body_length = n - LLS_FRAME_CRC_SIZE;
    const uint32_t crc = (uint32_t)raw[body_length] | ((uint32_t)raw[body_length + 1u] << 8)
                         | ((uint32_t)raw[body_length + 2u] << 16) | ((uint32_t)raw[body_length + 3u] << 24);
    if (lls_crc32(raw, body_length) != crc) {
        return bad(d, LLS_BAD_CRC);
    }
    lls_packet parsed;
    switch (lls_parse_body(raw, body_length, d->version, &parsed)) {
    case LLS_PARSE_OK:
        break;
    case LLS_PARSE_SHORT:
        return bad(d, LLS_BAD_SHORT);   /* unreachable: n >= header + CRC */
    case LLS_PARSE_VERSION:
        d->has_bad_version = 1u;
        d->last_bad_version = parsed.version;
        return bad(d, LLS_BAD_VERSION);
    case LLS_PARSE_TYPE:
        return bad(d, LLS_BAD_TYPE);
    case LLS_PARSE_LENGTH:
    default:
        return bad(d, LLS_BAD_LENGTH);
    }
    d->body_length = (uint16_t)body_length;
    d->frames += 1u;
    if (packet != NULL) {
        *packet = parsed;
    }
    return LLS_FRAME_VALID;
}

lls_frame_status lls_frame_decoder_push(lls_frame_decoder *decoder, uint8_t byte, lls_packet *packet)
{
    lls_frame_decoder *d = decoder;
    d->bytes += 1u;
    if (byte == LLS_FRAME_DELIMITER) {
        if (d->discarding) {           /* the over-long run ends here (already counted) */
            d->discarding = 0u;
            d->length = 0u;
            d->body_length = 0u;       /* another chunk has ended: no body (framing.h) */
            return LLS_FRAME_NONE;
        }
        if (d->length == 0u) {
            return LLS_FRAME_NONE;     /* idle delimiter, not a frame */
        }
        const lls_frame_status status = decode_chunk(d, packet);
        d->length = 0u;
        return status;
    }
    if (d->discarding) {
        return LLS_FRAME_NONE;
    }
    if (d->length >= LLS_FRAME_MAX_ENCODED) {   /* one byte more than the longest frame */
        d->length = 0u;
        d->discarding = 1u;
        return bad(d, LLS_BAD_OVERSIZE);
    }
    d->buffer[d->length++] = byte;
    return LLS_FRAME_NONE;
}

size_t lls_frame_decoder_feed(lls_frame_decoder *decoder, const uint8_t *data, size_t length, lls_packet *packet,
                              lls_frame_status *status)
{
    *status = LLS_FRAME_NONE;
    for (size_t i = 0; i < length; ++i) {
        if (lls_frame_decoder_push(decoder, data[i], packet) == LLS_FRAME_VALID) {
            *status = LLS_FRAME_VALID;
            return i + 1u;
        }
    }
    return length;
}

uint32_t lls_frame_decoder_bad_total(const lls_frame_decoder *decoder)
{
    uint32_t total = 0u;
    for (unsigned k = 0; k < (unsigned)LLS_BAD_CAUSE_COUNT; ++k) {
        total += decoder->bad[k];
    }
    return total;
}
