/* The board's work per control period on the mps2-an500 port: the strong
 * lls_board_tick that replaces main.c's weak placeholder, making the ELF a
 * motor board (lls_fw/board.h) on the HAL (lls_fw/hal.h). Each tick:
 *
 *   1. the time: lls_hal_time_us() (SysTick's clock on the plain build; on the
 *      PIL build the clock of the plant's SENSOR frame, hal_mps2.c); the board
 *      boots at the first tick;
 *   2. the host link: every byte UART0 received since the last tick ->
 *      lls_board_receive_bytes (bounded per tick); a new UART overrun ->
 *      lls_board_rx_error;
 *   3. the sensors (encoders, foot switches, gyro) -> lls_board_control;
 *   4. the motors: armed, the currents -> lls_hal_write_motor_currents (on the
 *      PIL build that sends the ACTUATOR frame: the plant waits for it, so it
 *      goes before the host's bytes); disarmed -> lls_hal_outputs_off;
 *   5. the board's queued frames -> UART0's TX ring, as much as fits (the
 *      rest waits in the board's own ring for the next tick).
 *
 * The board never waits for the host: a silent host is its watchdog's business.
 */
#include <stddef.h>
#include <stdint.h>

#include "lls_fw/board.h"
#include "lls_fw/hal.h"

void lls_board_tick(uint32_t elapsed_ticks);

/* Host bytes taken per tick at most (a bound on the tick's work; more wait in
 * the UART's ring, and past it in the UART: nothing is dropped here). */
#define HOST_RX_PER_TICK 512u

static lls_board s_board;                /* static storage: all zero before the first boot */
static uint8_t s_booted;
static uint32_t s_last_rx_overruns;

/* For a debugger (and the QEMU tests): ticks run, periods missed. */
volatile uint32_t lls_board_ticks, lls_board_missed_ticks;

static void receive_host_bytes(double now)
{
    uint8_t chunk[64];
    size_t n = 0u;
    for (uint32_t taken = 0u; taken < HOST_RX_PER_TICK; ++taken) {
        if (!lls_hal_uart_read_byte(&chunk[n])) {
            break;
        }
        if (++n == sizeof chunk) {
            (void)lls_board_receive_bytes(&s_board, chunk, n, now);
            n = 0u;
        }
    }
    if (n != 0u) {
        (void)lls_board_receive_bytes(&s_board, chunk, n, now);
    }
    uint32_t overruns = lls_hal_uart_rx_overruns();
    if (overruns != s_last_rx_overruns) {
        s_last_rx_overruns = overruns;
        lls_board_rx_error(&s_board);
    }
}

static void send_host_bytes(void)
{
    /* Two runs at most: the ring's oldest bytes up to its end, then from its start. */
    for (uint32_t run = 0u; run < 2u; ++run) {
        const uint8_t *data = NULL;
        size_t length = lls_board_tx_peek(&s_board, &data);
        size_t sent = 0u;
        while (sent < length && lls_hal_uart_write_byte(data[sent])) {
            ++sent;
        }
        lls_board_tx_consume(&s_board, sent);
        if (sent < length) {
            return;   /* UART0's ring is full */
        }
    }
}

void lls_board_tick(uint32_t elapsed_ticks)
{
    double now = (double)lls_hal_time_us() * 1e-6;
    if (!s_booted) {
        lls_board_params params;
        lls_board_default_params(&params);
        params.control_dt = 1.0 / (double)LLS_HAL_TICK_HZ;
        (void)lls_board_boot(&s_board, &params, now);   /* the defaults are valid */
        s_booted = 1u;
    }
    lls_board_ticks = lls_board_ticks + 1u;
    if (elapsed_ticks > 1u) {
        lls_board_missed_ticks = lls_board_missed_ticks + (elapsed_ticks - 1u);
    }

    receive_host_bytes(now);

    int32_t counts[LLS_HAL_NUM_MOTORS];
    uint8_t closed[LLS_HAL_NUM_FOOT_SWITCHES];
    double yaw_rate = 0.0;
    lls_hal_read_encoders(counts);
    lls_hal_read_foot_switches(closed);
    uint8_t has_gyro = (uint8_t)(lls_hal_has_gyro() && lls_hal_read_gyro(&yaw_rate));

    double current[LLS_HAL_NUM_MOTORS];
    lls_board_control(&s_board, now, counts, closed, has_gyro, yaw_rate, current, NULL);

    lls_board_status status;
    lls_board_get_status(&s_board, &status);
    if (status.armed) {
        lls_hal_write_motor_currents(current);
    } else {
        lls_hal_outputs_off();
    }

    send_host_bytes();
}
