/* The motor board's state machine (docs/serial_protocol.md, sections 3 and 4):
 * the host link's frames in, the 1 kHz control period, the frames to send out.
 *
 *   - lls_board_receive_bytes(): the bytes the UART received, through the frame
 *     decoder (framing.h); each bad frame is counted (rx_bad_frames, RX_ERROR),
 *     each valid host frame is acted on: HELLO (answered by BOARD_INFO),
 *     HEARTBEAT (feeds the host watchdog, nothing else does), ARM, CONFIG,
 *     STANCE_PLAN / SWING_PLAN (validated, held, answered by PLAN_ACK), the
 *     bench streams IMPEDANCE / CURRENT;
 *   - lls_board_control(): one control period: the host watchdog, encoder
 *     counts -> joint angles and rates, the leg servo (servo.h, built at the
 *     first ARM after a CONFIG from that period's sample and the held plans),
 *     the impedance law or a channel's bench stream, the current limit; it
 *     queues each CONTACT_EVENT at once (and again with the next
 *     event_repeats STATEs) and a STATE every state_decimation periods and in
 *     any period whose status changed;
 *   - every frame the board sends is numbered (sequence per direction, +1 per
 *     frame, from 1 after each boot) and queued in a TX byte ring inside the
 *     board, which the caller drains (lls_board_tx_take, or peek/consume for a
 *     DMA). A frame that does not fit is dropped whole and counted (its sequence
 *     number is spent, so the host sees the gap); nothing is overwritten.
 *
 * The behaviour is that of the Python model it replaces
 * (lls_sim/board/board_firmware.py, BoardFirmware) frame for frame, with its
 * arithmetic kept (board times are round((t - boot_time) 1e6) with ties to
 * even; rates are count differences over control_dt), so that host and board
 * compute the same numbers.
 *
 * Embedded rules: the caller owns lls_board (no allocation), no recursion, every
 * loop bounded by a constant or by the bytes passed in. Time `now` [s] since any
 * fixed origin (monotonic), passed in; angles [rad]; currents [A]; torques [N m].
 * Channel order: LLS_LEFT_HIP, LLS_LEFT_CRANK, LLS_RIGHT_HIP, LLS_RIGHT_CRANK;
 * feet LLS_LEFT, LLS_RIGHT.
 */
#ifndef LLS_FW_BOARD_H
#define LLS_FW_BOARD_H

#include <stddef.h>
#include <stdint.h>

#include "lls_fw/framing.h"
#include "lls_fw/plan.h"
#include "lls_fw/protocol.h"
#include "lls_fw/servo.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Bytes the TX ring holds: a STATE period's worst case (2 fresh events, every
 * repeat, the STATE: 2 x 49 + 16 x 49 + 91 bytes) twice over, plus replies. */
#ifndef LLS_BOARD_TX_CAPACITY
#define LLS_BOARD_TX_CAPACITY 2048u
#endif
/* CONTACT_EVENTs awaiting repeats; past it the oldest one's repeats are dropped (counted). */
#define LLS_BOARD_MAX_REPEATS 16u
/* CONFIG's STATE decimation range. */
#define LLS_BOARD_MAX_DECIMATION 1000u

/* Board constants (the model's FirmwareParams). */
typedef struct {
    double watchdog;            /* default host watchdog [s], > 0 (CONFIG may change it) */
    double control_dt;          /* control period [s], > 0: rates are count differences over it */
    double stream_timeout;      /* a bench stream silent this long [s] (> 0) leaves its channel free */
    uint32_t state_decimation;  /* default: a STATE every N periods, >= 1 */
    uint32_t event_repeats;     /* copies of each CONTACT_EVENT sent with the next STATEs (0: none) */
    uint16_t firmware_version;  /* BOARD_INFO */
    uint8_t board_id;           /* BOARD_INFO */
} lls_board_params;

/* What is wrong with a lls_board_params (lls_board_boot refuses them). */
typedef enum {
    LLS_BOARD_OK = 0,
    LLS_BOARD_BAD_WATCHDOG = 1,        /* not finite and > 0, or more than 65535 ms */
    LLS_BOARD_BAD_CONTROL_DT = 2,      /* not finite and > 0 */
    LLS_BOARD_BAD_STREAM_TIMEOUT = 3,  /* not finite and > 0 */
    LLS_BOARD_BAD_DECIMATION = 4       /* 0 */
} lls_board_params_result;

/* Counters since boot (mod 2^32). */
typedef struct {
    uint32_t rx_bytes;                          /* bytes fed to the frame decoder */
    uint32_t rx_frames;                         /* valid frames decoded (any type) */
    uint32_t rx_bad_frames;                     /* bad frames: the decoder's, a board -> host type, a refused
                                                   CONFIG / IMPEDANCE / CURRENT, lls_board_rx_error (STATE's) */
    uint32_t rx_bad_cause[LLS_BAD_CAUSE_COUNT]; /* the decoder's bad frames by cause (lls_bad_cause) */
    uint32_t plans_loaded;                      /* plans accepted (a re-send of the plan held not counted) */
    uint32_t plans_repeated;                    /* re-sends of the plan held (REPEATED) */
    uint32_t plans_rejected;                    /* plans refused, all reasons */
    uint32_t plans_rejected_by[LLS_PLAN_RESULT_COUNT];   /* by reason (index: lls_plan_result) */
    uint32_t stance_plans_late, swing_plans_late;        /* the servo's (0 before it runs) */
    uint32_t tx_frames;                         /* frames queued */
    uint32_t tx_bytes;                          /* their bytes */
    uint32_t tx_dropped_frames;                 /* frames that did not fit the TX ring */
    uint32_t event_repeats_dropped;             /* CONTACT_EVENTs whose remaining repeats were dropped */
} lls_board_counters;

/* The state a host test or a port reads (a snapshot). */
typedef struct {
    uint8_t armed;
    uint8_t configured;         /* a valid CONFIG since boot */
    uint8_t servo_running;      /* the leg servo is built */
    uint8_t status;             /* LLS_STATUS_* as a STATE now would show it */
    uint16_t faults;            /* latched LLS_FAULT_* (cleared by an accepted ARM) */
    uint16_t transient;         /* the one-STATE flags since the last STATE */
    uint8_t streaming;          /* channel bit mask: following a bench stream */
    uint8_t current_mode;       /* channel bit mask: under CURRENT */
    uint16_t last_command_seq;  /* sequence number of the last bench command applied */
    uint16_t last_rx_seq;       /* of the last valid host frame */
    uint16_t tx_seq;            /* of the last frame sent */
    uint32_t boot_count;        /* 1 at the first boot, +1 per boot */
    uint32_t state_decimation;  /* in force */
    uint32_t tx_pending;        /* bytes in the TX ring */
    uint32_t event_repeats_pending;   /* CONTACT_EVENTs with repeats left */
    double watchdog;            /* host watchdog in force [s] */
    double boot_time;           /* `now` of the boot [s] */
    double last_heartbeat_at;   /* [s] */
    uint64_t periods;           /* control periods since boot */
    int64_t step_index;         /* the servo's stance under way (0 before it runs) */
} lls_board_status;

/* ---- the state (the caller owns it; read it through the functions below) ---- */
typedef struct {
    lls_contact_event_msg event;
    uint32_t copies_left;
} lls_board_repeat;

typedef struct {
    lls_board_params params;
    uint32_t boot_count;
    double boot_time;
    /* arming, configuration */
    uint8_t armed, configured, has_servo;
    uint16_t faults, transient;
    lls_config_msg config;
    double watchdog;
    uint32_t decimation;
    double rad_per_count[LLS_NUM_MOTORS], gain[LLS_NUM_MOTORS], limit[LLS_NUM_MOTORS];
    double last_heartbeat_at;
    /* plans held until the servo runs */
    uint8_t pending_stance_held[LLS_NUM_SIDES], pending_swing_held[LLS_NUM_SIDES];
    lls_stance_plan pending_stance[LLS_NUM_SIDES];
    lls_swing_plan pending_swing[LLS_NUM_SIDES];
    lls_servo servo;
    lls_joint_setpoint setpoints[LLS_NUM_MOTORS];   /* the servo's, this period */
    /* bench streams */
    lls_joint_setpoint streamed[LLS_NUM_MOTORS];
    uint8_t streaming[LLS_NUM_MOTORS], current_mode[LLS_NUM_MOTORS];
    double stream_sample_time[LLS_NUM_MOTORS];      /* board time of each streamed setpoint's sample [s] */
    double stream_at[LLS_NUM_MOTORS];               /* when each channel's last bench frame came [s] */
    double current_setpoint[LLS_NUM_MOTORS];
    /* the 1 kHz loop */
    uint8_t has_last_counts;
    int32_t last_counts[LLS_NUM_MOTORS];
    double yaw_rate;                                 /* the gyro's last sample for STATE (NaN: none) */
    uint64_t periods;
    uint8_t status_sent_valid, status_sent;
    uint32_t repeat_count;
    lls_board_repeat repeats[LLS_BOARD_MAX_REPEATS];
    /* the host link */
    uint16_t last_command_seq, last_rx_seq, tx_seq;
    lls_frame_decoder decoder;
    uint32_t tx_head, tx_count;
    uint8_t tx[LLS_BOARD_TX_CAPACITY];
    lls_board_counters counters;   /* the decoder's and the servo's parts are filled by lls_board_get_counters */
} lls_board;

/* The model's defaults: watchdog 0.2 s, control_dt 1 ms, stream_timeout 20 ms,
 * decimation 5, 2 event repeats, firmware version 4, board id 0. */
void lls_board_default_params(lls_board_params *params);
lls_board_params_result lls_board_params_check(const lls_board_params *params);

/* Power-up / reset at time now: disarmed, unconfigured, no plans, fault RESET,
 * frame decoder and TX ring empty, and a BOARD_INFO queued (sequence number 1).
 * Only the boot count survives: it is the previous one + 1, so a board struct
 * must be all zero bytes before its first boot (static storage is), which then
 * is boot 1. Invalid params: the board is left untouched and the reason returned. */
lls_board_params_result lls_board_boot(lls_board *board, const lls_board_params *params, double now);

/* Bytes received from the host at time now: decoded; each bad frame counted,
 * each valid one acted on in order, its replies queued. Returns the valid frames. */
uint32_t lls_board_receive_bytes(lls_board *board, const uint8_t *bytes, size_t length, double now);

/* A bad frame the transport saw (a UART framing error, an RX overrun): counted, RX_ERROR. */
void lls_board_rx_error(lls_board *board);

/* One control period at time now: encoder counts, raw foot switches (nonzero:
 * closed), the gyro's yaw rate [rad/s] if has_gyro. Writes the winding currents
 * [A] to command and the joint torques [N m] they make (either may be NULL);
 * all zero while disarmed. Queues the CONTACT_EVENTs and the STATE. */
void lls_board_control(lls_board *board, double now, const int32_t counts[LLS_NUM_MOTORS],
                       const uint8_t contacts[LLS_NUM_SIDES], uint8_t has_gyro, double yaw_rate,
                       double current_out[LLS_NUM_MOTORS], double torque_out[LLS_NUM_MOTORS]);

/* Move up to capacity queued TX bytes to out; returns how many. */
size_t lls_board_tx_take(lls_board *board, uint8_t *out, size_t capacity);
/* Bytes queued. */
size_t lls_board_tx_pending(const lls_board *board);
/* The oldest queued bytes as one contiguous run (*data; a DMA's source), its length,
 * 0 if none; then lls_board_tx_consume the bytes actually sent. */
size_t lls_board_tx_peek(const lls_board *board, const uint8_t **data);
void lls_board_tx_consume(lls_board *board, size_t length);

/* Read-only views. */
void lls_board_get_counters(const lls_board *board, lls_board_counters *out);
void lls_board_get_status(const lls_board *board, lls_board_status *out);
/* 1 and the plan a leg holds (from the servo once it runs), else 0 (none yet, or side not a leg). */
int lls_board_held_stance_plan(const lls_board *board, unsigned side, lls_stance_plan *out);
int lls_board_held_swing_plan(const lls_board *board, unsigned side, lls_swing_plan *out);
/* The leg servo, NULL until it is built. */
const lls_servo *lls_board_servo(const lls_board *board);
/* The CONFIG in force, NULL before the first valid one. */
const lls_config_msg *lls_board_config(const lls_board *board);

#ifdef __cplusplus
}
#endif
#endif
