/* Frames on the wire: 0x00 | COBS(body | CRC-32(body), little-endian) | 0x00
 * (docs/serial_protocol.md, section 2; the Python reference is
 * lls_sim/board/framing.py).
 *
 * lls_frame_encode*() write one frame into a caller buffer.
 * lls_frame_decoder is the receiver: fed one byte at a time (from the UART
 * interrupt or a DMA buffer), it yields each valid frame's body and packet and
 * counts every bad frame by its cause, exactly as framing.FrameDecoder does:
 *   - a run of more than LLS_FRAME_MAX_ENCODED bytes without a delimiter is
 *     counted once as oversize and skipped up to the next 0x00;
 *   - a chunk between two delimiters: empty is idle (not counted); else the
 *     first failing check of cobs, short (decoded < header + CRC), crc,
 *     version (the version byte is remembered), type, length names its cause.
 * Its buffers are fixed (no allocation) and no input makes it read or write
 * out of them.
 */
#ifndef LLS_FW_FRAMING_H
#define LLS_FW_FRAMING_H

#include <stddef.h>
#include <stdint.h>

#include "lls_fw/protocol.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LLS_FRAME_DELIMITER 0x00u
#define LLS_FRAME_CRC_SIZE 4u
#define LLS_FRAME_MAX_ENCODED 160u   /* longest encoded frame accepted (between delimiters) */
#define LLS_FRAME_MAX_RAW (LLS_FRAME_MAX_ENCODED - 1u)                 /* its longest decoding: 159 */
#define LLS_FRAME_MAX_BODY (LLS_FRAME_MAX_RAW - LLS_FRAME_CRC_SIZE)     /* 155 */
#define LLS_FRAME_MAX_WIRE (LLS_FRAME_MAX_ENCODED + 2u)                 /* with both delimiters: 162 */

/* Bad-frame causes: the counter index, in framing.CAUSES' order. */
typedef enum {
    LLS_BAD_COBS = 0,
    LLS_BAD_SHORT = 1,
    LLS_BAD_CRC = 2,
    LLS_BAD_VERSION = 3,
    LLS_BAD_TYPE = 4,
    LLS_BAD_LENGTH = 5,
    LLS_BAD_OVERSIZE = 6,
    LLS_BAD_CAUSE_COUNT = 7
} lls_bad_cause;

/* What one byte completed. */
typedef enum {
    LLS_FRAME_NONE = 0,    /* nothing (inside a frame, an idle delimiter, skipping an over-long run) */
    LLS_FRAME_VALID = 1,   /* a valid frame: its body in decoder->body, its packet in *packet */
    LLS_FRAME_BAD = 2      /* a bad frame, counted; its cause in decoder->last_cause */
} lls_frame_status;

/* The receiver's state (the caller owns it; read it, change it only through the functions). */
typedef struct {
    uint8_t version;                          /* the version this end speaks */
    uint8_t discarding;                       /* inside an over-long run: skip to the next delimiter */
    uint16_t length;                          /* encoded bytes buffered, <= LLS_FRAME_MAX_ENCODED */
    uint8_t buffer[LLS_FRAME_MAX_ENCODED];    /* the frame under way, encoded */
    uint8_t body[LLS_FRAME_MAX_RAW];          /* after LLS_FRAME_VALID: the frame's body (header + payload) */
    uint16_t body_length;                     /* its length; 0 once another chunk has ended */
    /* counters (mod 2^32) */
    uint32_t frames;                          /* valid frames */
    uint32_t bytes;                           /* bytes fed */
    uint32_t bad[LLS_BAD_CAUSE_COUNT];        /* bad frames by cause */
    uint8_t last_cause;                       /* lls_bad_cause of the last bad frame */
    uint8_t has_bad_version;                  /* a version-mismatch frame was seen */
    uint8_t last_bad_version;                 /* the version byte of the last one */
} lls_frame_decoder;

/* Encode body[0 .. length) as one frame into out (capacity bytes). Returns the
 * frame's size (at most LLS_FRAME_MAX_WIRE), or 0 if length exceeds
 * LLS_FRAME_MAX_BODY (no receiver would accept it) or capacity is too small. */
size_t lls_frame_encode_body(const uint8_t *body, size_t length, uint8_t *out, size_t capacity);

/* Pack message (lls_pack_body) with seq and encode it as a frame; 0 on error. */
size_t lls_frame_encode(const lls_message *message, uint16_t seq, uint8_t *out, size_t capacity);

/* The same with another version byte. */
size_t lls_frame_encode_version(const lls_message *message, uint16_t seq, uint8_t version, uint8_t *out,
                                size_t capacity);

/* A fresh decoder for protocol version (LLS_PROTOCOL_VERSION): nothing buffered, counters 0. */
void lls_frame_decoder_init(lls_frame_decoder *decoder, uint8_t version);

/* Drop a partial frame (e.g. after the port was reopened); the counters stay. */
void lls_frame_decoder_reset(lls_frame_decoder *decoder);

/* Feed one byte. On LLS_FRAME_VALID the body is in decoder->body (until the
 * next delimiter that ends a non-empty chunk) and, if packet is not NULL, its
 * decoding in *packet (packet is not written otherwise). */
lls_frame_status lls_frame_decoder_push(lls_frame_decoder *decoder, uint8_t byte, lls_packet *packet);

/* Feed data[0 .. length) up to and including the byte that completes a valid
 * frame. Returns the bytes consumed; *status is LLS_FRAME_VALID if one
 * completed (then as for lls_frame_decoder_push), else LLS_FRAME_NONE. */
size_t lls_frame_decoder_feed(lls_frame_decoder *decoder, const uint8_t *data, size_t length, lls_packet *packet,
                              lls_frame_status *status);

/* The bad frames of all causes (mod 2^32). */
uint32_t lls_frame_decoder_bad_total(const lls_frame_decoder *decoder);

#ifdef __cplusplus
}
#endif
#endif
