/* CRC-32/ISO-HDLC of the board's serial frames (docs/serial_protocol.md, section 2).
 *
 * Poly 0x04C11DB7 reflected (0xEDB88320), init 0xFFFFFFFF, xorout 0xFFFFFFFF,
 * check value 0xCBF43926 for "123456789": the value of Python's zlib.crc32,
 * which the host (lls_sim.board.framing.crc32) uses. Table-driven, one const
 * 256-entry table (in flash on the board), no state outside the caller's.
 */
#ifndef LLS_FW_CRC32_H
#define LLS_FW_CRC32_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define LLS_CRC32_CHECK 0xCBF43926u   /* lls_crc32("123456789", 9) */

/* The CRC-32 of data[0 .. length). data may be NULL when length is 0. */
uint32_t lls_crc32(const uint8_t *data, size_t length);

/* Continue a CRC over more bytes, zlib style: crc is a finished value (0 for
 * none yet), so lls_crc32_update(lls_crc32(a, n), b, m) is the CRC of a | b. */
uint32_t lls_crc32_update(uint32_t crc, const uint8_t *data, size_t length);

#ifdef __cplusplus
}
#endif
#endif
