/* The sizes of the structures a host binding mirrors (lls_board's ctypes binding
 * checks its layouts against them when it loads the library). */
#ifndef LLS_FW_ABI_H
#define LLS_FW_ABI_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Which structure: the index into lls_abi_size(). */
typedef enum {
    LLS_ABI_SERVO_CONFIG = 0,
    LLS_ABI_STANCE_PLAN = 1,
    LLS_ABI_SWING_PLAN = 2,
    LLS_ABI_SERVO_INPUT = 3,
    LLS_ABI_LEG_EVENT = 4,
    LLS_ABI_JOINT_SETPOINT = 5,
    LLS_ABI_SERVO_COUNTERS = 6,
    LLS_ABI_SERVO = 7,
    LLS_ABI_BOARD_PARAMS = 8,
    LLS_ABI_BOARD_COUNTERS = 9,
    LLS_ABI_BOARD_STATUS = 10,
    LLS_ABI_BOARD = 11,
    LLS_ABI_CONFIG_MSG = 12,
    LLS_ABI_COUNT = 13
} lls_abi_struct;

/* sizeof the structure, 0 for an unknown index. */
uint32_t lls_abi_size(uint32_t which);

#ifdef __cplusplus
}
#endif
#endif
