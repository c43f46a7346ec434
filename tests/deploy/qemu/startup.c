/* Minimal Cortex-M4F startup for the qemu test image: vector table, .data/.bss init,
 * FPU enable, main, semihosting exit. */
#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
int main(void);
void Reset_Handler(void);
void semihost_exit(int ok);

static void Default_Handler(void)
{
  semihost_exit(0);
}

__attribute__((section(".isr_vector"), used))
static const void *const vectors[16] = {
  &_estack, (void *)Reset_Handler, (void *)Default_Handler, (void *)Default_Handler,
  (void *)Default_Handler, (void *)Default_Handler, (void *)Default_Handler, 0, 0, 0, 0,
  (void *)Default_Handler, (void *)Default_Handler, 0, (void *)Default_Handler,
  (void *)Default_Handler,
};

void Reset_Handler(void)
{
  uint32_t *src = &_sidata, *dst = &_sdata;
  while (dst < &_edata) *dst++ = *src++;
  for (dst = &_sbss; dst < &_ebss; ++dst) *dst = 0;
  /* CPACR: full access to CP10/CP11 (the FPU) */
  *(volatile uint32_t *)0xE000ED88u |= (0xFu << 20);
  __asm volatile("dsb\n isb");
  semihost_exit(main() == 0);
}

static int semihost(int op, const void *arg)
{
  register int r0 __asm("r0") = op;
  register const void *r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void semihost_write(const char *s)
{
  (void)semihost(0x04, s); /* SYS_WRITE0 */
}

void semihost_exit(int ok)
{
  /* SYS_EXIT: ADP_Stopped_ApplicationExit (exit 0) or ADP_Stopped_RunTimeErrorUnknown */
  (void)semihost(0x18, (const void *)(ok ? 0x20026u : 0x20023u));
  for (;;) {
  }
}

/* newlib's libm may set errno through __errno(); one static int is enough here. */
int *__errno(void)
{
  static int e;
  return &e;
}
