/* The firmware's main on the mps2-an500 reference port: bring the HAL up, then
 * run the board once per 1 kHz tick, sleeping in between.
 *
 * All hardware access goes through lls_fw/hal.h; the board's work per tick
 * (read the sensors, step the servo, write the currents, serve the host link)
 * is lls_board_tick(), which board_main.c defines (the board state machine,
 * lls_fw/board.h). The weak placeholder below, which does nothing, is what a
 * link without board_main.c gets (a strong lls_board_tick anywhere replaces it
 * without touching this file). The tick is SysTick's on the plain build and the
 * plant's SENSOR frame on the processor-in-the-loop build (hal_mps2.c).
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
