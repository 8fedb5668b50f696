/* The firmware's main on the mps2-an500 reference port: bring the HAL up, then
 * run the board once per 1 kHz tick, sleeping in between.
 *
 * All hardware access goes through lls_fw/hal.h; the board's work per tick
 * (read the sensors, step the servo, write the currents, serve the host link)
 * is lls_board_tick(). Until the board state machine provides it, the weak
 * placeholder below does nothing (the core is linked whole, so a strong
 * lls_board_tick anywhere in the core (src/) replaces it without touching this file).
 */
#include <stdint.h>

#include "lls_fw/hal.h"

/* One control period. elapsed_ticks: ticks since the previous call, 1 on time,
 * n > 1 when the previous call overran by n - 1 periods (count them; do not run
 * n steps). Main loop. */
void lls_board_tick(uint32_t elapsed_ticks);

__attribute__((weak)) void lls_board_tick(uint32_t elapsed_ticks)
{
    (void)elapsed_ticks;   /* placeholder: replaced by the board state machine */
}

int main(void)
{
    lls_hal_init();
    for (;;) {
        uint32_t elapsed = lls_hal_tick_take();
        if (elapsed != 0u) {
            lls_board_tick(elapsed);
        } else {
            lls_hal_idle();
        }
    }
}
