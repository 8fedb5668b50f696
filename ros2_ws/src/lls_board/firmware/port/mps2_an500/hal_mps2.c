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
 *   - QEMU paces neither UART direction by the baud rate: a byte written to DATA
 *     goes to the chardev at once (TX interrupt right after), and the next
 *     received byte is offered only after DATA has been read (so QEMU itself
 *     never overruns the one-byte buffer: it holds the rest in the chardev).
 *     The RX interrupt is raised when a byte arrives with RX_INTEN set, not
 *     when RX_INTEN is set over a byte already waiting.
 *   - QEMU's serial_hd(n) is UART n: with -nographic UART0 is the console;
 *     -serial pty / -serial tcp:... -serial ... connects UART0, then UART1, ...
 *
 * Here:
 *   UART0  the host link (the serial protocol), RX and TX rings driven by its
 *          interrupts;
 *   the plant link (LLS_MPS2_PIL builds only, lls_mps2_an500_pil.elf): the
 *          processor-in-the-loop harness's SENSOR frames in, ACTUATOR frames
 *          out (pil_frames.h), on the LAN9118 Ethernet controller (0xA0000000,
 *          IRQ 13) or on UART1, standing in for the encoders, foot switches,
 *          gyro and motor drivers; a valid SENSOR frame is the 1 kHz tick and
 *          its clock the board's time (no SysTick);
 *   SysTick (the plain build, lls_mps2_an500.elf) 1 kHz from the 25 MHz CPU
 *          clock, the control tick and the microsecond clock; the sensors are
 *          stubs there (encoders 0, switches open, no gyro) and the currents are
 *          only held in s_motor_amps (readable with a debugger).
 */
#include <stdint.h>

#include "lls_fw/hal.h"

#ifdef LLS_MPS2_PIL
#include "pil_frames.h"
#endif

/* ---- registers ---------------------------------------------------------- */
#define MPS2_SYSCLK_HZ 25000000u

#define REG32(addr) (*(volatile uint32_t *)(uintptr_t)(addr))

#define MPS2_UART0_BASE 0x40004000u   /* host link */
#define MPS2_UART1_BASE 0x40005000u   /* PIL: sensor / actuator frames */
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
#define MPS2_IRQ_UART1_RX 2u
#define MPS2_IRQ_UART1_TX 3u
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
#define NVIC_ISPR0 REG32(0xE000E200u)
#define NVIC_IPR(n) (*(volatile uint8_t *)(uintptr_t)(0xE000E400u + (n)))

#define SYSTICK_RELOAD (MPS2_SYSCLK_HZ / LLS_HAL_TICK_HZ - 1u)   /* 24999 */
#define SYSCLK_PER_US (MPS2_SYSCLK_HZ / 1000000u)               /* 25 */

/* Priorities (lower = more urgent): the UART ahead of the tick, both short. */
#define PRIO_UART 0x40u
#define PRIO_SYSTICK 0x80u

/* The reference port's current limit [A]: the robot's drive limit
 * (lls_description.motors.DriveLimits.current, paper V-D), which the
 * host's CONFIG also sends; a lower one here would cut the gait's peaks. */
#define MPS2_MOTOR_CURRENT_LIMIT_A 12.0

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

/* ---- a UART with RX / TX rings ------------------------------------------
 * The RX interrupt moves bytes into the RX ring; when the ring is full it
 * leaves the byte in the UART and masks its RX interrupt until the main loop
 * has taken one (a real UART then overruns, which the overflow interrupt
 * counts; QEMU holds the rest in its chardev: nothing is lost). The TX ring is
 * drained by the TX interrupt, one byte per interrupt. */
#define RING_SIZE 256u   /* a power of two */

typedef struct {
    uint32_t base;
    uint32_t rx_irq;
    volatile uint32_t rx_head;   /* written by the RX interrupt */
    volatile uint32_t rx_tail;   /* written by the main loop */
    volatile uint32_t rx_overruns;
    volatile uint8_t rx_masked;  /* the RX ring was full: RX interrupt off */
    volatile uint8_t tx_busy;    /* a byte is in the UART */
    volatile uint32_t tx_head;   /* written by the main loop */
    volatile uint32_t tx_tail;   /* written by the TX interrupt */
    volatile uint8_t rx_ring[RING_SIZE];
    volatile uint8_t tx_ring[RING_SIZE];
} mps2_uart;

static void uart_rx_isr(mps2_uart *u)
{
    UART_INTSTATUS(u->base) = UART_INT_RX;
    while (UART_STATE(u->base) & UART_STATE_RXFULL) {
        uint32_t head = u->rx_head;
        if (head - u->rx_tail >= RING_SIZE) {
            UART_CTRL(u->base) &= ~UART_CTRL_RX_INTEN;   /* the main loop turns it back on */
            u->rx_masked = 1u;
            return;
        }
        u->rx_ring[head & (RING_SIZE - 1u)] = (uint8_t)UART_DATA(u->base);
        __asm volatile("dmb" ::: "memory");
        u->rx_head = head + 1u;
    }
}

static void uart_tx_isr(mps2_uart *u)
{
    UART_INTSTATUS(u->base) = UART_INT_TX;
    uint32_t tail = u->tx_tail;
    if (tail != u->tx_head && !(UART_STATE(u->base) & UART_STATE_TXFULL)) {
        UART_DATA(u->base) = u->tx_ring[tail & (RING_SIZE - 1u)];
        u->tx_tail = tail + 1u;
    } else if (tail == u->tx_head) {
        u->tx_busy = 0u;
    }
}

static uint8_t uart_read(mps2_uart *u, uint8_t *byte)
{
    uint32_t tail = u->rx_tail;
    if (tail == u->rx_head) {
        return 0u;
    }
    __asm volatile("dmb" ::: "memory");
    *byte = u->rx_ring[tail & (RING_SIZE - 1u)];
    u->rx_tail = tail + 1u;
    if (u->rx_masked) {
        /* Room again: RX interrupt back on, and run it now for the byte that
         * waits in the UART (it raised no interrupt of its own while masked). */
        uint32_t primask = irq_save();
        u->rx_masked = 0u;
        UART_CTRL(u->base) |= UART_CTRL_RX_INTEN;
        NVIC_ISPR0 = 1u << u->rx_irq;
        irq_restore(primask);
    }
    return 1u;
}

static uint8_t uart_write(mps2_uart *u, uint8_t byte)
{
    uint8_t queued = 1u;
    uint32_t primask = irq_save();
    if (!u->tx_busy && !(UART_STATE(u->base) & UART_STATE_TXFULL)) {
        u->tx_busy = 1u;
        UART_DATA(u->base) = byte;   /* the TX interrupt follows when it has gone */
    } else if (u->tx_head - u->tx_tail < RING_SIZE) {
        u->tx_ring[u->tx_head & (RING_SIZE - 1u)] = byte;
        u->tx_head = u->tx_head + 1u;
    } else {
        queued = 0u;
    }
    irq_restore(primask);
    return queued;
}

static void uart_init(mps2_uart *u, uint32_t base, uint32_t rx_irq)
{
    u->base = base;
    u->rx_irq = rx_irq;
    UART_CTRL(base) = 0u;
    UART_BAUDDIV(base) = MPS2_SYSCLK_HZ / LLS_HOST_BAUD;   /* 217 (QEMU does not pace by it) */
    UART_STATE(base) = UART_STATE_RXOVR | UART_STATE_TXOVR;
    UART_INTSTATUS(base) = UART_INT_TX | UART_INT_RX | UART_INT_TXO | UART_INT_RXO;
    UART_CTRL(base) = UART_CTRL_TX_EN | UART_CTRL_RX_EN | UART_CTRL_TX_INTEN | UART_CTRL_RX_INTEN |
                      UART_CTRL_RXO_INTEN;
    NVIC_IPR(rx_irq) = PRIO_UART;
    NVIC_IPR(rx_irq + 1u) = PRIO_UART;   /* its TX interrupt */
    NVIC_ISER0 = (1u << rx_irq) | (1u << (rx_irq + 1u));
}

static mps2_uart s_host;   /* UART0 */

void UART0RX_Handler(void);
void UART0RX_Handler(void)
{
    uart_rx_isr(&s_host);
}

void UART0TX_Handler(void);
void UART0TX_Handler(void)
{
    uart_tx_isr(&s_host);
}

#ifdef LLS_MPS2_PIL
static mps2_uart s_plant;   /* UART1 */

void UART1RX_Handler(void);
void UART1RX_Handler(void)
{
    uart_rx_isr(&s_plant);
}

void UART1TX_Handler(void);
void UART1TX_Handler(void)
{
    uart_tx_isr(&s_plant);
}
#endif

/* A UART's own one-byte buffer overran (a byte came before the last was read). */
void UARTOVF_Handler(void);
void UARTOVF_Handler(void)
{
    if (UART_STATE(MPS2_UART0_BASE) & UART_STATE_RXOVR) {
        s_host.rx_overruns = s_host.rx_overruns + 1u;
    }
    UART_STATE(MPS2_UART0_BASE) = UART_STATE_RXOVR | UART_STATE_TXOVR;
    UART_INTSTATUS(MPS2_UART0_BASE) = UART_INT_RXO | UART_INT_TXO;
#ifdef LLS_MPS2_PIL
    if (UART_STATE(MPS2_UART1_BASE) & UART_STATE_RXOVR) {
        s_plant.rx_overruns = s_plant.rx_overruns + 1u;
    }
    UART_STATE(MPS2_UART1_BASE) = UART_STATE_RXOVR | UART_STATE_TXOVR;
    UART_INTSTATUS(MPS2_UART1_BASE) = UART_INT_RXO | UART_INT_TXO;
#endif
}

/* ---- the host link (UART0) ---------------------------------------------- */
uint8_t lls_hal_uart_read_byte(uint8_t *byte)
{
    return uart_read(&s_host, byte);
}

#ifdef LLS_MPS2_PIL
static void close_period(void);
#endif

uint8_t lls_hal_uart_write_byte(uint8_t byte)
{
#ifdef LLS_MPS2_PIL
    close_period();   /* the plant's answer first: QEMU sends a UART byte in ~7 us of the vCPU */
#endif
    return uart_write(&s_host, byte);
}

uint32_t lls_hal_uart_rx_overruns(void)
{
    return s_host.rx_overruns;
}

/* ---- motor outputs (both builds) ---------------------------------------- */
static double s_motor_amps[LLS_HAL_NUM_MOTORS];
static volatile uint8_t s_motors_enabled;

static void hold_currents(const double amps[LLS_HAL_NUM_MOTORS])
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
}

void lls_hal_outputs_off(void)
{
    /* Fault-safe: plain stores, no lock, no call. On a real board: disable the
     * bridge drivers' enable pins first, then zero the current references.
     * PIL: the next ACTUATOR frame says so (from a fault none comes: the
     * harness sees the board fall silent and cuts the torques). */
    s_motors_enabled = 0u;
    for (uint32_t i = 0u; i < LLS_HAL_NUM_MOTORS; ++i) {
        s_motor_amps[i] = 0.0;
    }
}

#ifndef LLS_MPS2_PIL
/* ======================= plain build: SysTick, stub sensors ============== */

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

/* ---- sensors and motors: stubs ------------------------------------------
 * The encoders, foot switches, gyro and motor drivers are not hardware on
 * this build: encoders read 0 counts, switches open, no gyro, and the motor
 * currents are only held in s_motor_amps. The PIL build (LLS_MPS2_PIL) takes
 * them from the harness on UART1. */
void lls_hal_read_encoders(int32_t counts[LLS_HAL_NUM_MOTORS])
{
    for (uint32_t i = 0u; i < LLS_HAL_NUM_MOTORS; ++i) {
        counts[i] = 0;
    }
}

void lls_hal_read_foot_switches(uint8_t closed[LLS_HAL_NUM_FOOT_SWITCHES])
{
    for (uint32_t i = 0u; i < LLS_HAL_NUM_FOOT_SWITCHES; ++i) {
        closed[i] = 0u;
    }
}

uint8_t lls_hal_has_gyro(void)
{
    return 0u;
}

uint8_t lls_hal_read_gyro(double *yaw_rate)
{
    (void)yaw_rate;
    return 0u;
}

void lls_hal_write_motor_currents(const double amps[LLS_HAL_NUM_MOTORS])
{
    hold_currents(amps);
}

static void tick_init(void)
{
    SCB_SHPR3 = (SCB_SHPR3 & 0x00FFFFFFu) | (PRIO_SYSTICK << 24);
    SYST_RVR = SYSTICK_RELOAD;
    SYST_CVR = 0u;
    SYST_CSR = SYST_CSR_CLKSOURCE_CPU | SYST_CSR_TICKINT | SYST_CSR_ENABLE;
}

#else
/* ======================= PIL build: the plant's frames =================== */
/* The plant (the harness) sends its SENSOR frames on either of two channels,
 * the same frame bytes on both (pil_frames.h), and the board answers each on
 * the channel it came from:
 *   UART1      a byte stream (COBS frames delimited by 0x00);
 *   Ethernet   the board's LAN9118 (QEMU: -netdev dgram,... -net nic), one frame per
 *              packet: destination, source, ethertype LLS_PIL_ETHERTYPE, then
 *              the frame. QEMU hands a UART one byte per round trip of its
 *              main loop and the vCPU (24 us per received byte here, 6 us per
 *              sent one: a period's 88 bytes take 1.3-1.7 ms), a packet in
 *              one, so this is the channel that holds 1 kHz.
 * The sample of the current period is the last valid SENSOR frame. */
static lls_pil_decoder s_uart_decoder, s_eth_decoder;
static lls_pil_sensor s_sample;
static volatile uint32_t s_clock;        /* s_sample.clock, read by lls_hal_time_us in any context */
static uint8_t s_period_open;            /* a SENSOR frame was taken and not yet answered */
static uint8_t s_reply_on_eth;           /* the open period's frame came by Ethernet */

/* ---- the LAN9118 (SMSC LAN9220 on the real MPS2; QEMU models a LAN9118) --
 * Only what QEMU's model (hw/net/lan9118.c) needs: MAC RX/TX on, promiscuous,
 * an interrupt (active high, push-pull) per received packet (RX status FIFO
 * level 0); received words are little-endian, the packet's 4-byte CRC follows
 * it in the FIFO and counts in the status word's length. */
#define ETH_BASE 0xA0000000u   /* AN500 (QEMU mps2.c ethernet_base; 0x40200000 on AN385/386) */
#define ETH_RX_DATA REG32(ETH_BASE + 0x00u)
#define ETH_TX_DATA REG32(ETH_BASE + 0x20u)
#define ETH_RX_STATUS REG32(ETH_BASE + 0x40u)
#define ETH_TX_STATUS REG32(ETH_BASE + 0x48u)
#define ETH_IRQ_CFG REG32(ETH_BASE + 0x54u)
#define ETH_INT_STS REG32(ETH_BASE + 0x58u)
#define ETH_INT_EN REG32(ETH_BASE + 0x5Cu)
#define ETH_BYTE_TEST REG32(ETH_BASE + 0x64u)
#define ETH_FIFO_INT REG32(ETH_BASE + 0x68u)
#define ETH_TX_CFG REG32(ETH_BASE + 0x70u)
#define ETH_RX_FIFO_INF REG32(ETH_BASE + 0x7Cu)
#define ETH_TX_FIFO_INF REG32(ETH_BASE + 0x80u)
#define ETH_PMT_CTRL REG32(ETH_BASE + 0x84u)
#define ETH_MAC_CSR_CMD REG32(ETH_BASE + 0xA4u)
#define ETH_MAC_CSR_DATA REG32(ETH_BASE + 0xA8u)
#define ETH_BYTE_TEST_VALUE 0x87654321u
#define ETH_IRQ_EN_HIGH_PUSHPULL 0x111u          /* IRQ_EN | IRQ_POL | IRQ_TYPE */
#define ETH_INT_RSFL (1u << 3)                   /* RX status FIFO above its level */
#define ETH_TX_ON (1u << 1)
#define ETH_MAC_CR 1u
#define ETH_MAC_CR_ON 0x0014000Cu                /* FDPX | PRMS | TXEN | RXEN */
#define ETH_MAC_CSR_BUSY 0x80000000u
#define ETH_HEADER 14u
#define ETH_MAX_PACKET 128u                      /* longest packet kept; longer ones are dropped */
#define MPS2_IRQ_ETHERNET 13u

static const uint8_t s_eth_header[ETH_HEADER] = {
    0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,          /* to anyone: the plant */
    0x02, 0x00, 0x00, 0x00, 0x00, 0x01,          /* a locally administered address */
    (uint8_t)(LLS_PIL_ETHERTYPE >> 8), (uint8_t)LLS_PIL_ETHERTYPE};
static uint8_t s_eth_present;
static volatile uint8_t s_eth_pending;   /* the interrupt saw a packet */

void ETHERNET_Handler(void);
void ETHERNET_Handler(void)
{
    ETH_INT_STS = ETH_INT_RSFL;
    s_eth_pending = 1u;
}

static void eth_init(void)
{
    /* Every MPS2 AN500 has one (QEMU's too); where nothing answers at ETH_BASE
     * this read is a bus fault, i.e. outputs off and halted: not a board to run. */
    if (ETH_BYTE_TEST != ETH_BYTE_TEST_VALUE) {
        return;   /* something else there: UART1 only */
    }
    for (uint32_t i = 0u; i < 100000u && !(ETH_PMT_CTRL & 1u); ++i) {
    }   /* READY */
    ETH_MAC_CSR_DATA = ETH_MAC_CR_ON;
    ETH_MAC_CSR_CMD = ETH_MAC_CSR_BUSY | ETH_MAC_CR;
    for (uint32_t i = 0u; i < 100000u && (ETH_MAC_CSR_CMD & ETH_MAC_CSR_BUSY); ++i) {
    }
    ETH_TX_CFG = ETH_TX_ON;
    ETH_FIFO_INT = 0x48000000u;          /* the reset value: RX status level 0 */
    ETH_INT_STS = 0xFFFFFFFFu;
    ETH_INT_EN = ETH_INT_RSFL;
    ETH_IRQ_CFG = ETH_IRQ_EN_HIGH_PUSHPULL;
    NVIC_IPR(MPS2_IRQ_ETHERNET) = PRIO_UART;
    NVIC_ISER0 = 1u << MPS2_IRQ_ETHERNET;
    s_eth_present = 1u;
}

/* One received packet into the decoder; 1 if it was a valid SENSOR frame (in *out). */
static uint8_t eth_receive_one(lls_pil_sensor *out)
{
    uint32_t status = ETH_RX_STATUS;
    uint32_t length = (status >> 16) & 0x3FFFu;   /* with the 4-byte CRC */
    uint32_t words = (length + 3u) / 4u;
    uint8_t packet[ETH_MAX_PACKET];
    for (uint32_t i = 0u; i < words; ++i) {
        uint32_t w = ETH_RX_DATA;
        for (uint32_t k = 0u; k < 4u; ++k) {
            uint32_t at = 4u * i + k;
            if (at < sizeof packet) {
                packet[at] = (uint8_t)(w >> (8u * k));
            }
        }
    }
    if (length < ETH_HEADER + 4u || length > sizeof packet ||
        packet[12] != (uint8_t)(LLS_PIL_ETHERTYPE >> 8) || packet[13] != (uint8_t)LLS_PIL_ETHERTYPE) {
        return 0u;   /* not ours */
    }
    uint8_t valid = 0u;
    (void)lls_pil_decoder_push(&s_eth_decoder, 0x00u, out);   /* a packet is one frame: start afresh */
    for (uint32_t i = ETH_HEADER; i < length - 4u; ++i) {
        if (lls_pil_decoder_push(&s_eth_decoder, packet[i], out) == LLS_PIL_VALID) {
            valid = 1u;
        }
    }
    return valid;
}

static uint8_t eth_take(lls_pil_sensor *out)
{
    if (!s_eth_present || !s_eth_pending) {
        return 0u;
    }
    s_eth_pending = 0u;
    while ((ETH_RX_FIFO_INF >> 16) & 0xFFu) {
        if (eth_receive_one(out)) {
            s_eth_pending = 1u;   /* look again at the next call: more may wait */
            return 1u;
        }
    }
    return 0u;
}

static void eth_send(const uint8_t *frame, size_t n)
{
    uint32_t length = ETH_HEADER + (uint32_t)n;
    ETH_TX_DATA = (1u << 13) | (1u << 12) | length;   /* command A: first and last segment, buffer size */
    ETH_TX_DATA = length;                              /* command B: packet length (tag 0) */
    uint32_t w = 0u;
    for (uint32_t i = 0u; i < length; ++i) {
        uint8_t byte = i < ETH_HEADER ? s_eth_header[i] : frame[i - ETH_HEADER];
        w |= (uint32_t)byte << (8u * (i & 3u));
        if ((i & 3u) == 3u || i + 1u == length) {
            ETH_TX_DATA = w;
            w = 0u;
        }
    }
    if ((ETH_TX_FIFO_INF >> 16) & 0xFFu) {
        (void)ETH_TX_STATUS;   /* keep the TX status FIFO from filling */
    }
}

/* ---- the period ----------------------------------------------------------- */
/* The ACTUATOR frame answering the open period, with the outputs as they are now. */
static void answer_period(void)
{
    lls_pil_actuator a;
    uint8_t wire[LLS_PIL_MAX_WIRE];
    a.seq = s_sample.seq;
    a.bad_frames = s_uart_decoder.bad_frames + s_eth_decoder.bad_frames;
    a.enabled = s_motors_enabled;
    for (uint32_t i = 0u; i < LLS_HAL_NUM_MOTORS; ++i) {
        a.current[i] = s_motors_enabled ? s_motor_amps[i] : 0.0;
    }
    size_t n = lls_pil_encode_actuator(&a, wire, sizeof wire);
    if (s_reply_on_eth) {
        eth_send(wire, n);
    } else {
        for (size_t i = 0u; i < n; ++i) {
            (void)uart_write(&s_plant, wire[i]);   /* 48 bytes into a 256-byte ring that the plant drains */
        }
    }
    s_period_open = 0u;
}

/* The period's outputs are final once the tick has written them
 * (lls_hal_write_motor_currents) or turned them off (lls_hal_outputs_off, from
 * a disarmed board): its ACTUATOR frame goes out at the first of
 * lls_hal_write_motor_currents, the tick's first host byte
 * (lls_hal_uart_write_byte) and the next lls_hal_tick_take. */
static void close_period(void)
{
    if (s_period_open) {
        answer_period();
    }
}

uint64_t lls_hal_time_us(void)
{
    return (uint64_t)s_clock * (1000000u / LLS_HAL_TICK_HZ);
}

static void latch(const lls_pil_sensor *sample, uint8_t on_eth)
{
    s_sample = *sample;
    s_clock = sample->clock;
    s_reply_on_eth = on_eth;
    s_period_open = 1u;
}

/* 1 when a SENSOR frame has come (its sample latched): the period's tick. A
 * period not answered yet is answered first. */
uint32_t lls_hal_tick_take(void)
{
    close_period();
    lls_pil_sensor sample;
    if (eth_take(&sample)) {
        latch(&sample, 1u);
        return 1u;
    }
    uint8_t byte;
    while (uart_read(&s_plant, &byte)) {
        if (lls_pil_decoder_push(&s_uart_decoder, byte, &sample) == LLS_PIL_VALID) {
            latch(&sample, 0u);
            return 1u;   /* any further bytes stay in the ring for the next call */
        }
    }
    return 0u;
}

void lls_hal_idle(void)
{
    /* Masked, check, then WFI: a byte or packet that arrives after the check still wakes it. */
    uint32_t primask = irq_save();
    if (s_plant.rx_tail == s_plant.rx_head && !s_eth_pending) {
        __asm volatile("dsb\n\twfi" ::: "memory");
    }
    irq_restore(primask);
}

void lls_hal_read_encoders(int32_t counts[LLS_HAL_NUM_MOTORS])
{
    for (uint32_t i = 0u; i < LLS_HAL_NUM_MOTORS; ++i) {
        counts[i] = s_sample.counts[i];
    }
}

void lls_hal_read_foot_switches(uint8_t closed[LLS_HAL_NUM_FOOT_SWITCHES])
{
    for (uint32_t i = 0u; i < LLS_HAL_NUM_FOOT_SWITCHES; ++i) {
        closed[i] = s_sample.closed[i];
    }
}

uint8_t lls_hal_has_gyro(void)
{
    return 1u;   /* the plant's frame has a gyro field (valid or not, per frame) */
}

uint8_t lls_hal_read_gyro(double *yaw_rate)
{
    if (!s_sample.gyro_valid) {
        return 0u;
    }
    *yaw_rate = s_sample.yaw_rate;
    return 1u;
}

/* The motor drivers' command is the ACTUATOR frame: it goes out now, ending the period. */
void lls_hal_write_motor_currents(const double amps[LLS_HAL_NUM_MOTORS])
{
    hold_currents(amps);
    close_period();
}

static void tick_init(void)
{
    lls_pil_decoder_init(&s_uart_decoder);
    lls_pil_decoder_init(&s_eth_decoder);
    uart_init(&s_plant, MPS2_UART1_BASE, MPS2_IRQ_UART1_RX);
    eth_init();
    /* No SysTick: the plant's frames are the tick (and it would only cost the
     * host's CPU 1000 timer interrupts a second). */
}
#endif

/* ---- start-up ----------------------------------------------------------- */
void lls_hal_init(void)
{
    lls_hal_outputs_off();
    uart_init(&s_host, MPS2_UART0_BASE, MPS2_IRQ_UART0_RX);
    NVIC_IPR(MPS2_IRQ_UART_OVF) = PRIO_UART;
    NVIC_ISER0 = 1u << MPS2_IRQ_UART_OVF;
    tick_init();
}
