/* The motor board's hardware interface: the only functions a port implements,
 * and the only place the firmware touches hardware.
 *
 * The portable core (the sources in src/: servo, plans, protocol, the board state
 * machine) never includes a register header; it runs unchanged in the host library and
 * on the board. A port (port/<board>/hal_*.c) implements every function below;
 * the reference port is port/mps2_an500 (QEMU's Cortex-M7 MPS2 board).
 *
 * Contexts. There are two: the main loop (thread mode, lowest priority) and
 * interrupts (the port's own: SysTick, UART RX/TX, ... and the fault handlers).
 * Each function says from which it may be called. "Main loop" functions are
 * not reentrant and must not be called from an interrupt. None of them blocks
 * or allocates; each returns in bounded time.
 *
 * Joint order everywhere: lls_fw/servo.h's LLS_LEFT_HIP, LLS_LEFT_CRANK,
 * LLS_RIGHT_HIP, LLS_RIGHT_CRANK; foot switches: LLS_LEFT, LLS_RIGHT.
 * Units: encoder counts (raw, the board layer scales them to radians), A, us.
 */
#ifndef LLS_FW_HAL_H
#define LLS_FW_HAL_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define LLS_HAL_NUM_MOTORS 4u         /* = LLS_NUM_JOINTS, same order */
#define LLS_HAL_NUM_FOOT_SWITCHES 2u  /* = LLS_NUM_SIDES, same order */
#define LLS_HAL_TICK_HZ 1000u         /* the control tick */

/* ---- start-up ---------------------------------------------------------- */

/* Bring the board up with every motor output off (zero current, bridges
 * disabled), the UARTs running and the 1 kHz tick started.
 * Main loop, once, before any other function here. */
void lls_hal_init(void);

/* ---- time and the tick ------------------------------------------------- */

/* Monotonic time since lls_hal_init [us]. Never goes back; wraps after
 * 584 000 years. Any context (interrupts included). */
uint64_t lls_hal_time_us(void);

/* The 1 kHz tick. The port's tick interrupt (SysTick on mps2-an500) counts
 * ticks; this returns how many ticks have passed since its previous call and
 * clears that count, atomically: 0 none, 1 on time, n > 1 the main loop was
 * late and n - 1 ticks were missed (the caller counts them, it does not run
 * its step n times). Main loop. */
uint32_t lls_hal_tick_take(void);

/* Sleep until the next interrupt (WFI), or return at once. The main loop's
 * idle call between ticks; spurious returns are allowed. Main loop. */
void lls_hal_idle(void);

/* ---- sensors (sampled by the main loop right after a tick) ------------- */

/* The four joint encoders [counts], signed, as the encoder counts them (no
 * offset or scale; the board layer owns counts-per-radian and the zero).
 * A count that wraps its hardware counter is unwrapped by the port into the
 * int32 range. Main loop. */
void lls_hal_read_encoders(int32_t counts[LLS_HAL_NUM_MOTORS]);

/* The two foot switches, raw (no debounce: the servo debounces), 1 closed
 * (foot on the ground), 0 open. Main loop. */
void lls_hal_read_foot_switches(uint8_t closed[LLS_HAL_NUM_FOOT_SWITCHES]);

/* 1 if this board has a yaw-rate gyro, else 0; constant for a port. Any context. */
uint8_t lls_hal_has_gyro(void);

/* The gyro's yaw rate [rad/s] (about the body's vertical, the gyro's frame).
 * Returns 1 and writes *yaw_rate with a fresh sample, or 0 and leaves it
 * untouched (no gyro, or no valid sample this tick). Main loop. */
uint8_t lls_hal_read_gyro(double *yaw_rate);

/* ---- actuators ---------------------------------------------------------- */

/* Command the four motor currents [A] (torque-producing current, the sign of
 * the joint's positive direction). The port clamps each to its driver's
 * limit and outputs 0 for a NaN. Held until the next call. Main loop, once
 * per tick. */
void lls_hal_write_motor_currents(const double amps[LLS_HAL_NUM_MOTORS]);

/* Every motor output off now (zero current, bridges disabled) until the next
 * lls_hal_write_motor_currents. Any context, fault handlers included: it
 * touches only the driver registers, takes no lock and uses little stack. */
void lls_hal_outputs_off(void);

/* ---- the host link (a UART, byte stream; framing is the protocol's) ------ */

/* Take one received byte from the port's RX ring (filled by the UART's RX
 * interrupt). Returns 1 and writes *byte, or 0 if the ring is empty. Never
 * waits. Main loop. */
uint8_t lls_hal_uart_read_byte(uint8_t *byte);

/* Queue one byte for transmission (the TX interrupt drains the ring).
 * Returns 1 if queued, 0 if the TX ring is full (the byte is dropped; the
 * caller counts it). Never waits. Main loop. */
uint8_t lls_hal_uart_write_byte(uint8_t byte);

/* Bytes lost since lls_hal_init because the RX ring (or the UART's own
 * buffer) was full. Main loop. */
uint32_t lls_hal_uart_rx_overruns(void);

#ifdef __cplusplus
}
#endif
#endif
