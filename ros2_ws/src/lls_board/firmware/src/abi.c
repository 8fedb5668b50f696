/* Structure sizes for host bindings (abi.h). */
#include "lls_fw/abi.h"

#include "lls_fw/board.h"
#include "lls_fw/servo.h"

uint32_t lls_abi_size(uint32_t which)
{
    switch (which) {
    case LLS_ABI_SERVO_CONFIG: return (uint32_t)sizeof(lls_servo_config);
    case LLS_ABI_STANCE_PLAN: return (uint32_t)sizeof(lls_stance_plan);
    case LLS_ABI_SWING_PLAN: return (uint32_t)sizeof(lls_swing_plan);
    case LLS_ABI_SERVO_INPUT: return (uint32_t)sizeof(lls_servo_input);
    case LLS_ABI_LEG_EVENT: return (uint32_t)sizeof(lls_leg_event);
    case LLS_ABI_JOINT_SETPOINT: return (uint32_t)sizeof(lls_joint_setpoint);
    case LLS_ABI_SERVO_COUNTERS: return (uint32_t)sizeof(lls_servo_counters);
    case LLS_ABI_SERVO: return (uint32_t)sizeof(lls_servo);
    case LLS_ABI_BOARD_PARAMS: return (uint32_t)sizeof(lls_board_params);
    case LLS_ABI_BOARD_COUNTERS: return (uint32_t)sizeof(lls_board_counters);
    case LLS_ABI_BOARD_STATUS: return (uint32_t)sizeof(lls_board_status);
    case LLS_ABI_BOARD: return (uint32_t)sizeof(lls_board);
    case LLS_ABI_CONFIG_MSG: return (uint32_t)sizeof(lls_config_msg);
    default: return 0u;
    }
}
