/* COBS encode/decode into caller buffers (see cobs.h). */
#include "lls_fw/cobs.h"

size_t lls_cobs_max_encoded_length(size_t length)
{
    return length == 0u ? 1u : length + (length + 253u) / 254u;
}

lls_cobs_result lls_cobs_encode(const uint8_t *src, size_t length, uint8_t *dst, size_t capacity,
                                size_t *out_length)
{
    *out_length = 0u;
    if (capacity == 0u) {
        return LLS_COBS_CAPACITY;
    }
    size_t code_index = 0u;    /* where the open block's code byte goes */
    size_t out = 1u;           /* next byte to write */
    uint8_t code = 1u;         /* the open block's code: its data bytes + 1 */
    int open = 1;              /* a block is open (its code byte not yet written) */
    for (size_t i = 0; i < length; ++i) {
        if (!open) {           /* after a full 0xFF block, more input: open the next block */
            if (out >= capacity) {
                return LLS_COBS_CAPACITY;
            }
            code_index = out++;
            code = 1u;
            open = 1;
        }
        if (src[i] == 0u) {
            dst[code_index] = code;
            if (out >= capacity) {
                return LLS_COBS_CAPACITY;
            }
            code_index = out++;
            code = 1u;
        } else {
            if (out >= capacity) {
                return LLS_COBS_CAPACITY;
            }
            dst[out++] = src[i];
            ++code;
            if (code == 0xFFu) {   /* 254 data bytes: close the block without a zero */
                dst[code_index] = code;
                open = 0;
            }
        }
    }
    if (open) {
        dst[code_index] = code;
    }
    *out_length = out;
    return LLS_COBS_OK;
}

lls_cobs_result lls_cobs_decode(const uint8_t *src, size_t length, uint8_t *dst, size_t capacity,
                                size_t *out_length)
{
    *out_length = 0u;
    size_t in = 0u;
    size_t out = 0u;
    /* Each pass consumes a code byte and its block, so at most length passes. */
    while (in < length) {
        const uint8_t code = src[in++];
        if (code == 0u) {
            return LLS_COBS_ZERO_BYTE;
        }
        const size_t block = (size_t)code - 1u;
        if (block > length - in) {
            return LLS_COBS_TRUNCATED;
        }
        for (size_t k = 0; k < block; ++k) {
            const uint8_t b = src[in++];
            if (b == 0u) {
                return LLS_COBS_ZERO_BYTE;
            }
            if (out >= capacity) {
                return LLS_COBS_CAPACITY;
            }
            dst[out++] = b;
        }
        if (in < length && code != 0xFFu) {   /* the block ended at a zero (not the input's end) */
            if (out >= capacity) {
                return LLS_COBS_CAPACITY;
            }
            dst[out++] = 0u;
        }
    }
    *out_length = out;
    return LLS_COBS_OK;
}
