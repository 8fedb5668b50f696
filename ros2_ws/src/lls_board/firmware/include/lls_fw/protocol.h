/* The board's serial protocol, version 4 (docs/serial_protocol.md): message
 * types, their C structs, and the codec of a frame body (header + payload).
 *
 * A body is a 4-byte header (version u8, type u8, sequence number u16) and the
 * fixed little-endian payload of its type. lls_pack_body() writes one from a
 * message; lls_parse_body() is its inverse and names what is wrong with a body
 * (LLS_PARSE_SHORT / VERSION / TYPE / LENGTH, checked in that order) instead of
 * failing: a body that passes those checks always decodes. The Python reference
 * is lls_sim/board/protocol.py (pack_body, parse_body); CRC and COBS framing
 * are in framing.h.
 *
 * Values are written byte by byte, little-endian, floats by their IEEE 754 bit
 * patterns (NaN payloads included); no struct is ever cast onto the wire. The
 * structs below are the decoded values, not wire images.
 *
 * What the codec does not do: validate values. A CONFIG decodes whatever it
 * carries (the board checks its servo part with lls_servo_config_check), a plan
 * decodes its leg byte as is (lls_*_plan_check says BAD_SIDE).
 *
 * Packing masks what the reference masks: the IMPEDANCE / CURRENT channel mask
 * to LLS_ALL_MOTORS, CONFIG's debounce samples to at most 255, CONFIG's flags
 * rebuilt from the servo config (so undefined flag bits read from a frame are
 * dropped); integers wider than their field are truncated to it (a plan's
 * step_index to its low 32 bits).
 */
#ifndef LLS_FW_PROTOCOL_H
#define LLS_FW_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

#include "lls_fw/plan.h"
#include "lls_fw/servo.h"

#ifdef __cplusplus
extern "C" {
#endif

#define LLS_PROTOCOL_VERSION 4u
#define LLS_NUM_MOTORS 4u
#define LLS_ALL_MOTORS 0x0Fu          /* channel mask of all four channels */
#define LLS_HEADER_SIZE 4u            /* version, type, sequence number */

/* ---- message types (host -> board below 0x80, board -> host from 0x80) ---- */
#define LLS_MSG_HELLO 0x01u
#define LLS_MSG_HEARTBEAT 0x02u
#define LLS_MSG_ARM 0x03u
#define LLS_MSG_CONFIG 0x04u
#define LLS_MSG_IMPEDANCE 0x05u
#define LLS_MSG_CURRENT 0x06u
#define LLS_MSG_STANCE_PLAN 0x07u
#define LLS_MSG_SWING_PLAN 0x08u
#define LLS_MSG_STATE 0x81u
#define LLS_MSG_BOARD_INFO 0x82u
#define LLS_MSG_CONTACT_EVENT 0x83u
#define LLS_MSG_PLAN_ACK 0x84u

/* ---- payload sizes [bytes] ---- */
#define LLS_PAYLOAD_HELLO 4u
#define LLS_PAYLOAD_HEARTBEAT 4u
#define LLS_PAYLOAD_ARM 1u
#define LLS_PAYLOAD_CONFIG 126u
#define LLS_PAYLOAD_IMPEDANCE 85u
#define LLS_PAYLOAD_CURRENT 17u
#define LLS_PAYLOAD_STANCE_PLAN 93u
#define LLS_PAYLOAD_SWING_PLAN 45u
#define LLS_PAYLOAD_STATE 80u
#define LLS_PAYLOAD_BOARD_INFO 10u
#define LLS_PAYLOAD_CONTACT_EVENT 38u
#define LLS_PAYLOAD_PLAN_ACK 9u
#define LLS_MAX_PAYLOAD LLS_PAYLOAD_CONFIG
#define LLS_MAX_BODY (LLS_HEADER_SIZE + LLS_MAX_PAYLOAD)   /* 130 */

/* ---- fault flags (STATE faults) ---- */
#define LLS_FAULT_WATCHDOG 0x0001u        /* armed and no HEARTBEAT for the watchdog time */
#define LLS_FAULT_RESET 0x0002u           /* the board (re)booted */
#define LLS_FAULT_CURRENT_LIMIT 0x0004u   /* a current was clipped (last STATE interval) */
#define LLS_FAULT_RX_ERROR 0x0008u        /* a bad frame was received (last STATE interval) */
#define LLS_FAULT_NOT_CONFIGURED 0x0010u  /* ARM refused: no CONFIG since boot */
#define LLS_FAULT_HOST_DISARM 0x0020u     /* disarmed by the host (informational) */
#define LLS_FAULT_NO_PLAN 0x0040u         /* ARM refused: a leg lacks its stance or swing plan */
#define LLS_FAULT_PLAN_REJECTED 0x0080u   /* a plan was refused (last STATE interval) */

/* ---- status bits (STATE status) ---- */
#define LLS_STATUS_ARMED 0x01u
#define LLS_STATUS_CONFIGURED 0x02u
#define LLS_STATUS_CURRENT_MODE 0x04u
#define LLS_STATUS_SERVO 0x08u
#define LLS_STATUS_STREAMING 0x10u

/* ---- CONFIG flag bits (offset 125) ---- */
#define LLS_CRANK_ADAPT_STANCE_TIME 0x01u
#define LLS_SWING_ADAPT_STANCE_TIME 0x02u
#define LLS_CRANK_RESET_HERMITE 0x04u     /* crank reset profile hermite (clear: ramp_hold) */

/* ---- small enumerations of the payloads ---- */
#define LLS_ARM_DISARM 0u
#define LLS_ARM_ARM 1u
#define LLS_PLAN_KIND_STANCE 0u
#define LLS_PLAN_KIND_SWING 1u
/* CONTACT_EVENT kind: LLS_TOUCHDOWN 0 / LLS_LIFTOFF 1 (servo.h); legs: LLS_LEFT / LLS_RIGHT (plan.h). */

/* ---- messages ---- */
typedef struct {
    uint32_t host_time_us;           /* [us] mod 2^32, informational */
} lls_hello_msg;

typedef struct {
    uint32_t host_time_us;
} lls_heartbeat_msg;

typedef struct {
    uint8_t action;                  /* LLS_ARM_ARM / LLS_ARM_DISARM */
} lls_arm_msg;

typedef struct {
    uint32_t counts_per_rev;         /* encoder counts per motor turn, after quadrature */
    float gear_ratio;                /* motor turns per joint turn */
    float current_limit;             /* [A] */
    float torque_gain;               /* joint torque per winding current N eta k_t [N m/A] */
} lls_motor_config;

typedef struct {
    uint16_t watchdog_ms;            /* host watchdog [ms], 0 = keep the board's default */
    uint16_t state_decimation;       /* a STATE every N periods */
    lls_motor_config motors[LLS_NUM_MOTORS];
    lls_servo_config servo;          /* l0 .. debounce_samples; the plans bring the gains */
} lls_config_msg;

typedef struct {
    uint8_t mask;                    /* bit i: channel i's setpoint is in this frame */
    uint32_t sample_time_us;         /* board time of the STATE the setpoints answer, mod 2^32 */
    float position[LLS_NUM_MOTORS];  /* q_des [rad] */
    float velocity[LLS_NUM_MOTORS];  /* qd_des [rad/s] */
    float effort[LLS_NUM_MOTORS];    /* tau_ff [N m] */
    float kp[LLS_NUM_MOTORS];        /* [N m/rad] */
    float kd[LLS_NUM_MOTORS];        /* [N m s/rad] */
} lls_impedance_msg;

typedef struct {
    uint8_t mask;
    float current[LLS_NUM_MOTORS];   /* winding current [A] */
} lls_current_msg;

typedef struct {
    uint64_t board_time_us;          /* since boot */
    uint16_t last_command_seq;       /* last bench command applied */
    uint16_t last_rx_seq;            /* last valid host frame of any type */
    uint16_t faults;                 /* LLS_FAULT_* */
    uint8_t status;                  /* LLS_STATUS_* */
    uint8_t contacts;                /* bit 0 left, bit 1 right */
    uint16_t rx_bad_frames;          /* mod 2^16 */
    int32_t counts[LLS_NUM_MOTORS];  /* encoder counts (motor shaft, quadrature) */
    float rate[LLS_NUM_MOTORS];      /* [counts/s] */
    float current[LLS_NUM_MOTORS];   /* [A] */
    uint32_t step_index;             /* the stance under way */
    uint16_t plans_loaded;           /* mod 2^16 */
    uint16_t plans_rejected;         /* mod 2^16 */
    uint16_t plans_late;             /* mod 2^16 */
    float yaw_rate;                  /* the gyro's last sample [rad/s]; NaN without a gyro */
} lls_state_msg;

typedef struct {
    uint16_t firmware_version;
    uint8_t motor_count;
    uint8_t board_id;
    uint16_t watchdog_ms;
    uint32_t boot_count;
} lls_board_info_msg;

typedef struct {
    uint64_t board_time_us;          /* the event's first sample [us since boot] */
    uint8_t leg;                     /* LLS_LEFT / LLS_RIGHT */
    uint8_t kind;                    /* LLS_TOUCHDOWN / LLS_LIFTOFF */
    double hip_angle;                /* [rad] */
    double crank_angle;              /* [rad] */
    double yaw;                      /* [rad], NaN without a gyro */
    uint32_t step_index;
} lls_contact_event_msg;

typedef struct {
    uint16_t seq;                    /* sequence number of the plan frame answered */
    uint8_t kind;                    /* LLS_PLAN_KIND_STANCE / LLS_PLAN_KIND_SWING */
    uint8_t leg;                     /* the byte received */
    uint32_t step_index;
    uint8_t result;                  /* lls_plan_result */
} lls_plan_ack_msg;

/* One message: its type (LLS_MSG_*) selects the member. */
typedef struct {
    uint8_t type;
    union {
        lls_hello_msg hello;
        lls_heartbeat_msg heartbeat;
        lls_arm_msg arm;
        lls_config_msg config;
        lls_impedance_msg impedance;
        lls_current_msg current;
        lls_stance_plan stance_plan;  /* side byte as on the wire; step_index 0 .. 2^32 - 1 */
        lls_swing_plan swing_plan;
        lls_state_msg state;
        lls_board_info_msg board_info;
        lls_contact_event_msg contact_event;
        lls_plan_ack_msg plan_ack;
    };
} lls_message;

/* A decoded body: header fields and the message. */
typedef struct {
    uint8_t version;
    uint16_t seq;
    lls_message message;
} lls_packet;

/* What is wrong with a body (checked in this order). */
typedef enum {
    LLS_PARSE_OK = 0,
    LLS_PARSE_SHORT = 1,      /* shorter than the header */
    LLS_PARSE_VERSION = 2,    /* version byte != the expected one */
    LLS_PARSE_TYPE = 3,       /* not a message type */
    LLS_PARSE_LENGTH = 4      /* payload length != the type's size */
} lls_parse_result;

/* The payload size of a message type; 0 if type is not one. */
size_t lls_payload_size(uint8_t type);

/* Write message's payload into out (capacity bytes). Returns its size, or 0 if
 * the type is unknown or capacity is too small (nothing is written then). */
size_t lls_pack_payload(const lls_message *message, uint8_t *out, size_t capacity);

/* Write the body (header with LLS_PROTOCOL_VERSION, type, seq, then the payload).
 * Returns its size (LLS_HEADER_SIZE + payload), or 0 as lls_pack_payload. */
size_t lls_pack_body(const lls_message *message, uint16_t seq, uint8_t *out, size_t capacity);

/* The same with another version byte (to speak to / test against another version). */
size_t lls_pack_body_version(const lls_message *message, uint16_t seq, uint8_t version, uint8_t *out,
                             size_t capacity);

/* Decode body[0 .. length). *out is cleared first; from a body of at least
 * LLS_HEADER_SIZE bytes out->version, out->seq and out->message.type are the
 * header's (for LLS_PARSE_VERSION: the version seen) and the message is
 * decoded when the result is LLS_PARSE_OK. */
lls_parse_result lls_parse_body(const uint8_t *body, size_t length, uint8_t expected_version, lls_packet *out);

#ifdef __cplusplus
}
#endif
#endif
