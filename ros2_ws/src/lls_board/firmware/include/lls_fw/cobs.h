/* COBS (consistent overhead byte stuffing), the byte stuffing of the board's
 * serial frames (docs/serial_protocol.md, section 2): the encoding has no 0x00
 * byte, so 0x00 delimits frames.
 *
 * The same bytes as the host's Python `cobs` package (cobs.cobs.encode/decode):
 * an empty input encodes to 0x01, and a run of 254 non-zero bytes that ends the
 * input is one 0xFF block with no trailing 0x01 block.
 *
 * Both functions write into a caller buffer of an explicit capacity and never
 * read src past length or write dst past capacity; on an error *out_length is
 * 0 and dst's content is unspecified. No allocation, one bounded loop each.
 */
#ifndef LLS_FW_COBS_H
#define LLS_FW_COBS_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    LLS_COBS_OK = 0,
    LLS_COBS_CAPACITY = 1,     /* dst too small for the result */
    LLS_COBS_ZERO_BYTE = 2,    /* decode: a 0x00 byte in the encoded input */
    LLS_COBS_TRUNCATED = 3     /* decode: a code byte claims more bytes than the input has */
} lls_cobs_result;

/* The longest encoding of length bytes: length + ceil(length / 254), 1 for 0. */
size_t lls_cobs_max_encoded_length(size_t length);

/* Encode src[0 .. length) into dst (capacity bytes); *out_length: bytes written.
 * src may be NULL when length is 0. */
lls_cobs_result lls_cobs_encode(const uint8_t *src, size_t length, uint8_t *dst, size_t capacity,
                                size_t *out_length);

/* Decode src[0 .. length) into dst (capacity bytes; length - 1 always suffices);
 * *out_length: bytes written. An empty input decodes to nothing (LLS_COBS_OK);
 * a malformed one is an error, never an out-of-bounds access. */
lls_cobs_result lls_cobs_decode(const uint8_t *src, size_t length, uint8_t *dst, size_t capacity,
                                size_t *out_length);

#ifdef __cplusplus
}
#endif
#endif
