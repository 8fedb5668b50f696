/* Processor in the loop (PIL): the frames between the board's binary under QEMU
 * and the plant (the MuJoCo robot of the harness, lls_sim/board/pil.py), on
 * the mps2-an500's LAN9118 Ethernet controller (one frame per packet, the
 * default: it holds 1 kHz under QEMU) or its UART1 (a byte stream). They stand
 * in for the real board's sensor and motor driver wiring: encoders, foot
 * switches, gyro in; the four winding currents out.
 *
 * Frame (the host link's frame layer, docs/serial_protocol.md section 2,
 * without its protocol header):
 *
 *     COBS(body | CRC-32(body), little-endian) | 0x00
 *
 * CRC-32/ISO-HDLC (zlib.crc32) over the body; a 0x00 ends each frame (a 0x00
 * before one is an empty chunk: idle, not counted). All fields little-endian,
 * no padding. Bodies:
 *
 *   SENSOR (plant -> board, one per control period; it *is* the 1 kHz tick):
 *     off size
 *       0  1  kind        'S' (0x53)
 *       1  1  flags       bit 0 left foot switch closed, bit 1 right closed,
 *                         bit 2 the gyro sample below is valid
 *       2  4  seq         u32, the plant's frame number (1, 2, ...; echoed back)
 *       6  4  clock       u32, the board clock at the sample [control periods]:
 *                         the board's time is clock * 1 ms (it stands still while
 *                         the plant holds the robot before the first ARM)
 *      10 16  counts[4]   i32 encoder counts, channel order left_hip, left_crank,
 *                         right_hip, right_crank
 *      26  8  yaw_rate    f64 gyro yaw rate [rad/s] (0 when not valid)
 *     = 34 bytes of body, 38 with the CRC, 40 on the wire
 *
 *   ACTUATOR (board -> plant, one per SENSOR frame, as soon as the period's
 *            outputs are set, before its first host byte):
 *     off size
 *       0  1  kind        'A' (0x41)
 *       1  1  flags       bit 0 outputs enabled (armed: the currents are
 *                         driven), 0: every output off (currents 0)
 *       2  4  seq         u32, the seq of the SENSOR frame this period answered
 *       6  4  bad_frames  u32, SENSOR frames the board refused since boot
 *      10 32  current[4]  f64 winding currents [A], channel order as above
 *     = 42 bytes of body, 46 with the CRC, 48 on the wire
 *
 * Doubles, not floats: the currents and the yaw rate then cross the wire as the
 * board and the plant compute them, and a PIL run is the same arithmetic as the
 * board model linked into the simulator (the cost is 16 bytes per period).
 *
 * Lockstep: the board's period starts when a valid SENSOR frame is complete and
 * ends with its ACTUATOR frame; the plant steps its physics one period on that
 * frame and only then sends the next SENSOR frame. The board's clock is the
 * plant's (the board never waits for the host, only for the plant).
 *
 * The codec below is plain C (no hardware): the port's UART1 driver
 * (hal_mps2.c, LLS_MPS2_PIL) uses it; the Python side is lls_sim/board/pil.py.
 */
#ifndef LLS_MPS2_PIL_FRAMES_H
#define LLS_MPS2_PIL_FRAMES_H

#include <stddef.h>
#include <stdint.h>

#define LLS_PIL_NUM_MOTORS 4u

/* On Ethernet: one frame (its bytes as on UART1, the 0x00 included) per packet
 * of this ethertype (IEEE 802 local experimental). */
#define LLS_PIL_ETHERTYPE 0x88B5u

#define LLS_PIL_KIND_SENSOR 0x53u     /* 'S' */
#define LLS_PIL_KIND_ACTUATOR 0x41u   /* 'A' */

#define LLS_PIL_SENSOR_LEFT_CLOSED (1u << 0)
#define LLS_PIL_SENSOR_RIGHT_CLOSED (1u << 1)
#define LLS_PIL_SENSOR_GYRO_VALID (1u << 2)
#define LLS_PIL_ACTUATOR_ENABLED (1u << 0)

#define LLS_PIL_SENSOR_BODY 34u
#define LLS_PIL_ACTUATOR_BODY 42u
/* Longest frame on the wire: COBS adds 1 byte per 254, plus the 0x00. */
#define LLS_PIL_MAX_BODY LLS_PIL_ACTUATOR_BODY
#define LLS_PIL_MAX_ENCODED (LLS_PIL_MAX_BODY + 4u + 1u)   /* without the delimiter */
#define LLS_PIL_MAX_WIRE (LLS_PIL_MAX_ENCODED + 1u)

typedef struct {
    uint32_t seq;
    uint32_t clock;                          /* control periods */
    int32_t counts[LLS_PIL_NUM_MOTORS];
    uint8_t closed[2];                       /* left, right: 1 closed */
    uint8_t gyro_valid;
    double yaw_rate;
} lls_pil_sensor;

typedef struct {
    uint32_t seq;
    uint32_t bad_frames;
    uint8_t enabled;
    double current[LLS_PIL_NUM_MOTORS];
} lls_pil_actuator;

/* The receiver of SENSOR frames, fed one byte at a time. */
typedef struct {
    uint8_t buffer[LLS_PIL_MAX_ENCODED];
    uint8_t length;
    uint8_t discarding;                      /* an over-long run: skip to the next 0x00 */
    uint32_t frames;                         /* valid SENSOR frames */
    uint32_t bad_frames;                     /* anything else between two delimiters */
} lls_pil_decoder;

typedef enum { LLS_PIL_NONE = 0, LLS_PIL_VALID = 1, LLS_PIL_BAD = 2 } lls_pil_status;

void lls_pil_decoder_init(lls_pil_decoder *decoder);
/* One byte; LLS_PIL_VALID: a SENSOR frame ended with it and is in *out. */
lls_pil_status lls_pil_decoder_push(lls_pil_decoder *decoder, uint8_t byte, lls_pil_sensor *out);

/* The ACTUATOR frame of a (COBS, CRC, 0x00) into out; its size (<= LLS_PIL_MAX_WIRE),
 * 0 if capacity is too small. */
size_t lls_pil_encode_actuator(const lls_pil_actuator *a, uint8_t *out, size_t capacity);
/* The same for a SENSOR frame (the harness's side; for tests). */
size_t lls_pil_encode_sensor(const lls_pil_sensor *s, uint8_t *out, size_t capacity);

#endif
