/* Start-up code of the mps2-an500 reference port (QEMU's MPS2 board with the
 * AN500 Cortex-M7 image): the vector table, the reset handler and the fault
 * handler. Our own, not newlib's crt0: newlib's rdimon start-up locks up on this
 * board (docs: firmware-toolchain.md), so everything links with -nostartfiles.
 *
 * Reset: FPU on (CPACR CP10/CP11 full access, then dsb/isb, before the first
 * floating-point instruction) -> copy .data from its load image -> zero .bss ->
 * static constructors (__libc_init_array) -> main.
 *
 * Every fault (HardFault, and MemManage/BusFault/UsageFault, which escalate to it
 * as they are not enabled separately), NMI and any interrupt without a handler
 * go to one place that turns the motor outputs off (lls_hal_outputs_off) and
 * halts with interrupts masked: a fault ends in "stopped", never in a motor
 * left at its last current.
 *
 * Built with -DLLS_STARTUP_SEMIHOSTING (the QEMU test harness, test/qemu/): the
 * reset handler opens the semihosting console (initialise_monitor_handles) so
 * a test's main() can printf, and exit(main()) makes main's return value QEMU's
 * exit status; a fault prints "FAULT" and exits QEMU with status 1 instead of
 * halting, so a broken test fails at once rather than at its timeout.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifndef LLS_STARTUP_SEMIHOSTING
#include "lls_fw/hal.h"
#endif

/* From the linker script. */
extern uint32_t _sidata[];  /* .data's load image (code region) */
extern uint32_t _sdata[], _edata[];
extern uint32_t _sbss[], _ebss[];
extern uint32_t _estack[];  /* the initial main stack pointer */

int main(void);
void __libc_init_array(void);
#ifdef LLS_STARTUP_SEMIHOSTING
void initialise_monitor_handles(void);
#endif

void Reset_Handler(void) __attribute__((noreturn));
void Fault_Handler(void) __attribute__((naked));   /* never returns (branches to lls_fault_halt) */
void lls_fault_halt(uint32_t exc_return) __attribute__((noreturn, used));

/* Handlers a port may define (strong symbols in hal_mps2.c); the rest go to the fault path. */
#define LLS_WEAK_FAULT __attribute__((weak, alias("Fault_Handler")))
void SVC_Handler(void) LLS_WEAK_FAULT;
void DebugMon_Handler(void) LLS_WEAK_FAULT;
void PendSV_Handler(void) LLS_WEAK_FAULT;
void SysTick_Handler(void) LLS_WEAK_FAULT;
void UART0RX_Handler(void) LLS_WEAK_FAULT;
void UART0TX_Handler(void) LLS_WEAK_FAULT;
void UART1RX_Handler(void) LLS_WEAK_FAULT;
void UART1TX_Handler(void) LLS_WEAK_FAULT;
void UARTOVF_Handler(void) LLS_WEAK_FAULT;
void ETHERNET_Handler(void) LLS_WEAK_FAULT;

/* Cortex-M7 system registers. */
#define LLS_SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)
#define LLS_SCB_CCR (*(volatile uint32_t *)0xE000ED14u)
#define LLS_SCB_CFSR (*(volatile uint32_t *)0xE000ED28u)
#define LLS_SCB_HFSR (*(volatile uint32_t *)0xE000ED2Cu)
#define LLS_CCR_DIV_0_TRP (1u << 4)

/* 16 system exceptions + the AN500's 32 interrupts (QEMU hw/arm/mps2.c: num-irq 32).
 * IRQ numbers on mps2-an385/386/500: UART0 RX 0 / TX 1, UART1 RX 2 / TX 3,
 * UART2 RX 4 / TX 5, timers 8, 9, dual timer 10, UART0-2 overflow (ORed) 12,
 * the LAN9118 Ethernet controller 13. */
#define LLS_NUM_IRQ 32u
typedef void (*lls_vector)(void);
__attribute__((section(".isr_vector"), used)) const lls_vector lls_vector_table[16u + LLS_NUM_IRQ] = {
    (lls_vector)(uintptr_t)_estack,  /* 0: initial MSP */
    Reset_Handler,                   /* 1 */
    Fault_Handler,                   /* 2: NMI */
    Fault_Handler,                   /* 3: HardFault */
    Fault_Handler,                   /* 4: MemManage */
    Fault_Handler,                   /* 5: BusFault */
    Fault_Handler,                   /* 6: UsageFault */
    0, 0, 0, 0,                      /* 7-10: reserved */
    SVC_Handler,                     /* 11 */
    DebugMon_Handler,                /* 12 */
    0,                               /* 13: reserved */
    PendSV_Handler,                  /* 14 */
    SysTick_Handler,                 /* 15 */
    /* 16 + n: IRQ n */
    UART0RX_Handler, UART0TX_Handler, UART1RX_Handler, UART1TX_Handler,   /* 0-3 */
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,           /* 4-7 */
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,           /* 8-11 */
    UARTOVF_Handler, ETHERNET_Handler, Fault_Handler, Fault_Handler,      /* 12-15 */
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,           /* 16-19 */
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,           /* 20-23 */
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,           /* 24-27 */
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,           /* 28-31 */
};

void Reset_Handler(void)
{
    /* The FPU first: nothing below may run a floating-point instruction
     * before CP10/CP11 have full access (an UsageFault: NOCP otherwise). */
    LLS_SCB_CPACR |= (0xFu << 20);
    __asm volatile("dsb\n\tisb" ::: "memory");

    /* An integer division by zero faults (-> outputs off) instead of
     * quietly giving 0. */
    LLS_SCB_CCR |= LLS_CCR_DIV_0_TRP;

    memcpy(_sdata, _sidata, (size_t)((uintptr_t)_edata - (uintptr_t)_sdata));
    memset(_sbss, 0, (size_t)((uintptr_t)_ebss - (uintptr_t)_sbss));
    __libc_init_array();

#ifdef LLS_STARTUP_SEMIHOSTING
    initialise_monitor_handles();
    exit(main());
#else
    (void)main();     /* the firmware's main never returns; if it does: stop */
    Fault_Handler();
    for (;;) {
    }
#endif
}

/* Every fault lands here. The faulting stack may be the reason for the fault
 * (an overflow), so the handler first moves MSP back to the top of the stack
 * region, then continues in C with EXC_RETURN (LR) as its argument. */
void Fault_Handler(void)
{
    __asm volatile(
        "cpsid i\n\t"
        "mov r0, lr\n\t"
        "ldr r1, =_estack\n\t"
        "msr msp, r1\n\t"
        "b lls_fault_halt\n\t"
        ".ltorg\n\t");
}

/* What the fault was, for a debugger attached to the halted board (in .bss: a
 * reset clears them). The faulting stack is not read: it may be unreadable. */
volatile uint32_t lls_fault_cfsr, lls_fault_hfsr, lls_fault_exc_return, lls_fault_count;

void lls_fault_halt(uint32_t exc_return)
{
#ifndef LLS_STARTUP_SEMIHOSTING
    lls_hal_outputs_off();   /* first, before anything that could fault again */
#endif
    lls_fault_cfsr = LLS_SCB_CFSR;
    lls_fault_hfsr = LLS_SCB_HFSR;
    lls_fault_exc_return = exc_return;
    lls_fault_count = lls_fault_count + 1u;
#ifdef LLS_STARTUP_SEMIHOSTING
    {
        /* Semihosting straight from the fault, without newlib: SYS_WRITE0 (0x04)
         * a message, then SYS_EXIT (0x18) with ADP_Stopped_RunTimeErrorUnknown
         * (0x20023), which QEMU turns into exit status 1. */
        static const char msg[] = "FAULT: HardFault/NMI/unexpected interrupt (test aborted)\n";
        register uint32_t r0 __asm("r0") = 0x04u;
        register const void *r1 __asm("r1") = msg;
        __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
        r0 = 0x18u;
        r1 = (const void *)0x20023u;
        __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    }
#endif
    for (;;) {
        __asm volatile("wfi");
    }
}

/* newlib's __libc_init_array / __libc_fini_array call these; with
 * -nostartfiles nothing else defines them. Nothing to do here. */
void _init(void) {}
void _fini(void) {}
