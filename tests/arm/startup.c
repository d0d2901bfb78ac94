/* Start-up code for the emulated Cortex-M7 test runs (QEMU mps2-an500, semihosting).
 * Test harness only: the flight library itself needs none of this. */
#include <stdint.h>
#include <stdlib.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern int main(void);
extern void initialise_monitor_handles(void);

void Reset_Handler(void);
void Fault_Handler(void);

void Reset_Handler(void)
{
    uint32_t *src = &_sidata;
    uint32_t *dst = &_sdata;
    volatile uint32_t *const cpacr = (volatile uint32_t *)0xE000ED88u;
    while (dst < &_edata) {
        *dst++ = *src++;
    }
    for (dst = &_sbss; dst < &_ebss; ++dst) {
        *dst = 0u;
    }
    /* enable CP10/CP11 (the FPU) before any floating-point instruction */
    *cpacr |= (0xFu << 20);
    __asm volatile("dsb\n\tisb" ::: "memory");
    initialise_monitor_handles();
    exit(main());
}

void Fault_Handler(void)
{
    exit(99);
}

/* Vector table: initial stack pointer, then handlers (Thumb addresses). Held as
 * integers because ISO C has no conversion from an object address to a function pointer. */
__attribute__((section(".isr_vector"), used)) const uintptr_t vector_table[16] = {
    (uintptr_t)&_estack,
    (uintptr_t)Reset_Handler,
    (uintptr_t)Fault_Handler, /* NMI */
    (uintptr_t)Fault_Handler, /* HardFault */
    (uintptr_t)Fault_Handler, /* MemManage */
    (uintptr_t)Fault_Handler, /* BusFault */
    (uintptr_t)Fault_Handler, /* UsageFault */
    0, 0, 0, 0,
    (uintptr_t)Fault_Handler, /* SVC */
    (uintptr_t)Fault_Handler, /* DebugMon */
    0,
    (uintptr_t)Fault_Handler, /* PendSV */
    (uintptr_t)Fault_Handler, /* SysTick */
};

/* newlib's exit() runs __libc_fini_array, which calls _fini (normally from crti.o, left
 * out with -nostartfiles); the tests register no destructors. */
void _fini(void);
void _fini(void) {}
