/* lls_fw/hal.h on QEMU's mps2-an500 (MPS2 + AN500 FPGA image, Cortex-M7): the
 * reference port the processor-in-the-loop harness runs.
 *
 * What QEMU 7.2 models, checked in its sources (hw/arm/mps2.c,
 * hw/char/cmsdk-apb-uart.c, hw/timer/armv7m_systick.c):
 *   - SYSCLK 25 MHz: the CPU clock (SysTick CLKSOURCE = 1) and the UARTs' PCLK.
 *     SysTick's external reference clock (CLKSOURCE = 0) is a 1 MHz REFCLK.
 *   - CMSDK APB UARTs: UART0 0x40004000 (IRQ RX 0, TX 1), UART1 0x40005000
 *     (RX 2, TX 3), UART2 0x40006000 (RX 4, TX 5); the overrun interrupts of
 *     UART0-2 are ORed onto IRQ 12. Registers: DATA 0x00, STATE 0x04 (TXFULL
 *     bit 0, RXFULL 1, TX/RX overrun 2/3, write 1 to clear), CTRL 0x08 (TX_EN 0,
 *     RX_EN 1, TX_INTEN 2, RX_INTEN 3, TXO_INTEN 4, RXO_INTEN 5), INTSTATUS 0x0c
 *     (TX 0, RX 1, TXO 2, RXO 3, write 1 to clear), BAUDDIV 0x10 (>= 16, else QEMU
 *     ignores it). One byte of buffer each way; always 8N1.
 *   - QEMU's serial_hd(n) is UART n: with -nographic UART0 is the console;
 *     -serial pty / -serial tcp:... -serial ... connects UART0, then UART1, ...
 *
 * Here:
 *   UART0  the host link (the serial protocol), 115200 8N1, RX and TX rings
 *          driven by its interrupts;
 *   UART1  sensor and actuator frames from / to the processor-in-the-loop
 *          harness, standing in for the encoders, foot switches, gyro and
 *          motor drivers of the real board (TODO, see below);
 *   SysTick 1 kHz from the 25 MHz CPU clock, the control tick and the
 *          microsecond clock.
 */
#include <stdint.h>

#include "lls_fw/hal.h"

/* ---- registers ---------------------------------------------------------- */
#define MPS2_SYSCLK_HZ 25000000u

#define REG32(addr) (*(volatile uint32_t *)(uintptr_t)(addr))

#define MPS2_UART0_BASE 0x40004000u   /* host link */
#define MPS2_UART1_BASE 0x40005000u   /* sensor / actuator frames (PIL harness) */
#define UART_DATA(b) REG32((b) + 0x00u)
#define UART_STATE(b) REG32((b) + 0x04u)
#define UART_CTRL(b) REG32((b) + 0x08u)
#define UART_INTSTATUS(b) REG32((b) + 0x0Cu)
#define UART_BAUDDIV(b) REG32((b) + 0x10u)
#define UART_STATE_TXFULL (1u << 0)
#define UART_STATE_RXFULL (1u << 1)
#define UART_STATE_TXOVR (1u << 2)
#define UART_STATE_RXOVR (1u << 3)
#define UART_CTRL_TX_EN (1u << 0)
#define UART_CTRL_RX_EN (1u << 1)
#define UART_CTRL_TX_INTEN (1u << 2)
#define UART_CTRL_RX_INTEN (1u << 3)
#define UART_CTRL_RXO_INTEN (1u << 5)
#define UART_INT_TX (1u << 0)
#define UART_INT_RX (1u << 1)
#define UART_INT_TXO (1u << 2)
#define UART_INT_RXO (1u << 3)

#define MPS2_IRQ_UART0_RX 0u
#define MPS2_IRQ_UART0_TX 1u
#define MPS2_IRQ_UART_OVF 12u

#define LLS_HOST_BAUD 115200u

#define SYST_CSR REG32(0xE000E010u)
#define SYST_RVR REG32(0xE000E014u)
#define SYST_CVR REG32(0xE000E018u)
#define SYST_CSR_ENABLE (1u << 0)
#define SYST_CSR_TICKINT (1u << 1)
#define SYST_CSR_CLKSOURCE_CPU (1u << 2)
#define SCB_ICSR REG32(0xE000ED04u)
#define SCB_ICSR_PENDSTSET (1u << 26)
#define SCB_SHPR3 REG32(0xE000ED20u)
#define NVIC_ISER0 REG32(0xE000E100u)
#define NVIC_IPR(n) (*(volatile uint8_t *)(uintptr_t)(0xE000E400u + (n)))

#define SYSTICK_RELOAD (MPS2_SYSCLK_HZ / LLS_HAL_TICK_HZ - 1u)   /* 24999 */
#define SYSCLK_PER_US (MPS2_SYSCLK_HZ / 1000000u)               /* 25 */

/* Priorities (lower = more urgent): the UART ahead of the tick, both short. */
#define PRIO_UART 0x40u
#define PRIO_SYSTICK 0x80u

/* The reference port's current limit [A] (a placeholder: the real board's
 * driver limit goes here). */
#define MPS2_MOTOR_CURRENT_LIMIT_A 10.0

/* ---- critical sections (PRIMASK) ---------------------------------------- */
static inline uint32_t irq_save(void)
{
    uint32_t primask;
    __asm volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
    return primask;
}

static inline void irq_restore(uint32_t primask)
{
    __asm volatile("msr primask, %0" ::"r"(primask) : "memory");
}

/* ---- tick and time ------------------------------------------------------ */
static volatile uint64_t s_ticks;        /* SysTick interrupts since init */
static volatile uint32_t s_ticks_pending; /* not yet taken by the main loop */

void SysTick_Handler(void);
void SysTick_Handler(void)
{
    s_ticks = s_ticks + 1u;
    s_ticks_pending = s_ticks_pending + 1u;
}

uint64_t lls_hal_time_us(void)
{
    uint32_t primask = irq_save();
    uint64_t ticks = s_ticks;
    uint32_t val = SYST_CVR;
    if (SCB_ICSR & SCB_ICSR_PENDSTSET) {
        /* The counter wrapped and its interrupt has not run (we are masked, or
         * in a higher-priority handler): count that tick and read again. */
        ticks += 1u;
        val = SYST_CVR;
    }
    irq_restore(primask);
    /* SysTick interrupts as the counter goes 1 -> 0; 0 is the first clock of the
     * new period, then RELOAD, RELOAD - 1, ..., 1 the last: the clocks elapsed
     * since the tick are 0 at val 0, else RELOAD + 1 - val. (Taking RELOAD - val
     * instead steps time back 1 ms at every tick: QEMU with -icount sleep=off
     * reads val 0 right after the tick.) */
    uint32_t elapsed = (val == 0u) ? 0u : SYSTICK_RELOAD + 1u - val;
    return ticks * 1000u + (uint64_t)(elapsed / SYSCLK_PER_US);
}

uint32_t lls_hal_tick_take(void)
{
    uint32_t primask = irq_save();
    uint32_t n = s_ticks_pending;
    s_ticks_pending = 0u;
    irq_restore(primask);
    return n;
}

void lls_hal_idle(void)
{
    /* Masked, check, then WFI: a tick that arrives after the check still wakes
     * the WFI (a pending interrupt does, even masked), so no tick is slept over. */
    uint32_t primask = irq_save();
    if (s_ticks_pending == 0u) {
        __asm volatile("dsb\n\twfi" ::: "memory");
    }
    irq_restore(primask);
}

/* ---- the host link: UART0 with RX / TX rings ---------------------------- */
#define RX_RING_SIZE 256u   /* powers of two */
#define TX_RING_SIZE 256u

static volatile uint8_t s_rx_ring[RX_RING_SIZE];
static volatile uint32_t s_rx_head;   /* written by the RX interrupt */
static volatile uint32_t s_rx_tail;   /* written by the main loop */
static volatile uint32_t s_rx_overruns;

static volatile uint8_t s_tx_ring[TX_RING_SIZE];
static volatile uint32_t s_tx_head;   /* written by the main loop */
static volatile uint32_t s_tx_tail;   /* written by the TX interrupt */
static volatile uint8_t s_tx_busy;    /* a byte is in the UART */

void UART0RX_Handler(void);
void UART0RX_Handler(void)
{
    UART_INTSTATUS(MPS2_UART0_BASE) = UART_INT_RX;
    while (UART_STATE(MPS2_UART0_BASE) & UART_STATE_RXFULL) {
        uint8_t byte = (uint8_t)UART_DATA(MPS2_UART0_BASE);
        uint32_t head = s_rx_head;
        if (head - s_rx_tail < RX_RING_SIZE) {
            s_rx_ring[head & (RX_RING_SIZE - 1u)] = byte;
            __asm volatile("dmb" ::: "memory");
            s_rx_head = head + 1u;
        } else {
            s_rx_overruns = s_rx_overruns + 1u;
        }
    }
}

void UART0TX_Handler(void);
void UART0TX_Handler(void)
{
    UART_INTSTATUS(MPS2_UART0_BASE) = UART_INT_TX;
    uint32_t tail = s_tx_tail;
    if (tail != s_tx_head && !(UART_STATE(MPS2_UART0_BASE) & UART_STATE_TXFULL)) {
        UART_DATA(MPS2_UART0_BASE) = s_tx_ring[tail & (TX_RING_SIZE - 1u)];
        s_tx_tail = tail + 1u;
    } else if (tail == s_tx_head) {
        s_tx_busy = 0u;
    }
}

/* The UART's own one-byte buffer overran (a byte came before the last was read). */
void UARTOVF_Handler(void);
void UARTOVF_Handler(void)
{
    if (UART_STATE(MPS2_UART0_BASE) & UART_STATE_RXOVR) {
        s_rx_overruns = s_rx_overruns + 1u;
    }
    UART_STATE(MPS2_UART0_BASE) = UART_STATE_RXOVR | UART_STATE_TXOVR;
    UART_INTSTATUS(MPS2_UART0_BASE) = UART_INT_RXO | UART_INT_TXO;
}

uint8_t lls_hal_uart_read_byte(uint8_t *byte)
{
    uint32_t tail = s_rx_tail;
    if (tail == s_rx_head) {
        return 0u;
    }
    __asm volatile("dmb" ::: "memory");
    *byte = s_rx_ring[tail & (RX_RING_SIZE - 1u)];
    s_rx_tail = tail + 1u;
    return 1u;
}

uint8_t lls_hal_uart_write_byte(uint8_t byte)
{
    uint8_t queued = 1u;
    uint32_t primask = irq_save();
    if (!s_tx_busy && !(UART_STATE(MPS2_UART0_BASE) & UART_STATE_TXFULL)) {
        s_tx_busy = 1u;
        UART_DATA(MPS2_UART0_BASE) = byte;   /* the TX interrupt follows when it has gone */
    } else if (s_tx_head - s_tx_tail < TX_RING_SIZE) {
        s_tx_ring[s_tx_head & (TX_RING_SIZE - 1u)] = byte;
        s_tx_head = s_tx_head + 1u;
    } else {
        queued = 0u;
    }
    irq_restore(primask);
    return queued;
}

uint32_t lls_hal_uart_rx_overruns(void)
{
    return s_rx_overruns;
}

static void uart_init(uint32_t base)
{
    UART_CTRL(base) = 0u;
    UART_BAUDDIV(base) = MPS2_SYSCLK_HZ / LLS_HOST_BAUD;   /* 217 */
    UART_STATE(base) = UART_STATE_RXOVR | UART_STATE_TXOVR;
    UART_INTSTATUS(base) = UART_INT_TX | UART_INT_RX | UART_INT_TXO | UART_INT_RXO;
    UART_CTRL(base) = UART_CTRL_TX_EN | UART_CTRL_RX_EN | UART_CTRL_TX_INTEN | UART_CTRL_RX_INTEN |
                      UART_CTRL_RXO_INTEN;
}

/* ---- sensors and motors: UART1 sensor frames (processor-in-the-loop) ----
 * TODO(PIL): on this reference port the encoders, foot switches, gyro and the
 * motor drivers are not hardware: the processor-in-the-loop harness (the
 * simulator on the host, on QEMU's second serial port, UART1 at 0x40005000)
 * will send a sensor frame per tick (four encoder counts, two switches, the
 * gyro's yaw rate) and receive the four motor currents back as an actuator
 * frame. Until that frame format and its UART1 driver exist, the functions
 * below are stubs: encoders read 0 counts, switches open, no gyro, and the
 * motor currents are only held in s_motor_amps (readable with a debugger). */
static double s_motor_amps[LLS_HAL_NUM_MOTORS];
static volatile uint8_t s_motors_enabled;

void lls_hal_read_encoders(int32_t counts[LLS_HAL_NUM_MOTORS])
{
    for (uint32_t i = 0u; i < LLS_HAL_NUM_MOTORS; ++i) {
        counts[i] = 0;   /* TODO(PIL): from the last UART1 sensor frame */
    }
}

void lls_hal_read_foot_switches(uint8_t closed[LLS_HAL_NUM_FOOT_SWITCHES])
{
    for (uint32_t i = 0u; i < LLS_HAL_NUM_FOOT_SWITCHES; ++i) {
        closed[i] = 0u;   /* TODO(PIL): from the last UART1 sensor frame */
    }
}

uint8_t lls_hal_has_gyro(void)
{
    return 0u;   /* TODO(PIL): 1 once the sensor frame carries the gyro */
}

uint8_t lls_hal_read_gyro(double *yaw_rate)
{
    (void)yaw_rate;
    return 0u;   /* TODO(PIL): from the last UART1 sensor frame */
}

void lls_hal_write_motor_currents(const double amps[LLS_HAL_NUM_MOTORS])
{
    for (uint32_t i = 0u; i < LLS_HAL_NUM_MOTORS; ++i) {
        double a = amps[i];
        if (!(a == a)) {
            a = 0.0;   /* NaN */
        } else if (a > MPS2_MOTOR_CURRENT_LIMIT_A) {
            a = MPS2_MOTOR_CURRENT_LIMIT_A;
        } else if (a < -MPS2_MOTOR_CURRENT_LIMIT_A) {
            a = -MPS2_MOTOR_CURRENT_LIMIT_A;
        }
        s_motor_amps[i] = a;
    }
    s_motors_enabled = 1u;
    /* TODO(PIL): send s_motor_amps as an actuator frame on UART1. */
}

void lls_hal_outputs_off(void)
{
    /* Fault-safe: plain stores, no lock, no call. On a real board: disable the
     * bridge drivers' enable pins first, then zero the current references. */
    s_motors_enabled = 0u;
    for (uint32_t i = 0u; i < LLS_HAL_NUM_MOTORS; ++i) {
        s_motor_amps[i] = 0.0;
    }
    /* TODO(PIL): an "outputs off" actuator frame on UART1 (from a fault too). */
}

/* ---- start-up ----------------------------------------------------------- */
void lls_hal_init(void)
{
    lls_hal_outputs_off();

    uart_init(MPS2_UART0_BASE);
    NVIC_IPR(MPS2_IRQ_UART0_RX) = PRIO_UART;
    NVIC_IPR(MPS2_IRQ_UART0_TX) = PRIO_UART;
    NVIC_IPR(MPS2_IRQ_UART_OVF) = PRIO_UART;
    NVIC_ISER0 = (1u << MPS2_IRQ_UART0_RX) | (1u << MPS2_IRQ_UART0_TX) | (1u << MPS2_IRQ_UART_OVF);
    /* TODO(PIL): uart_init(MPS2_UART1_BASE) and its RX/TX interrupts (IRQ 2, 3)
     * for the sensor / actuator frames. */

    SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu) | (PRIO_SYSTICK << 24);
    SYST_RVR = SYSTICK_RELOAD;
    SYST_CVR = 0u;
    SYST_CSR = SYST_CSR_CLKSOURCE_CPU | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
}
