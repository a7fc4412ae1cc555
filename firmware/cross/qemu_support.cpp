#include "qemu_support.h"

#include <stdio.h>
#include <string.h>

namespace qemu {
namespace {

volatile uint32_t systick_wraps = 0;
constexpr uint32_t kSysTickReload = 0xFFFFFF;
volatile uint32_t* const kSysTickCtrl = reinterpret_cast<volatile uint32_t*>(0xE000E010);
volatile uint32_t* const kSysTickLoad = reinterpret_cast<volatile uint32_t*>(0xE000E014);
volatile uint32_t* const kSysTickVal = reinterpret_cast<volatile uint32_t*>(0xE000E018);
volatile uint32_t* const kScbIcsr = reinterpret_cast<volatile uint32_t*>(0xE000ED04);
constexpr uint32_t kIcsrPendStSet = 1u << 26;  // SysTick exception pending
double insn_per_tick = 0.0;

// ARM semihosting: bkpt 0xAB, r0 = operation, r1 = argument.
int semihost(int op, const void* arg) {
  register int r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void onSysTick() { systick_wraps = systick_wraps + 1; }

void startCounter() {
  *kSysTickLoad = kSysTickReload;
  *kSysTickVal = 0;
  *kSysTickCtrl = 7;  // processor clock, interrupt, enable
  while (*kSysTickVal == 0) {
  }  // VAL reads 0 until the first reload: only then is ticks() monotonic
  const uint64_t c0 = ticks();
  {
    register uint32_t n __asm__("r4") = 1000000u;
    __asm__ volatile("1: subs %0, %0, #1\n bne 1b" : "+r"(n) : : "cc");
  }
  const uint64_t c1 = ticks();
  insn_per_tick = 2000000.0 / static_cast<double>(c1 - c0);
}

uint64_t ticks() {
  // VAL can reload before the SysTick exception is taken (QEMU takes it at the next block of
  // code): a wrap count read then is one period (2^24 ticks, ~671 M instructions) behind, and a
  // difference of two readings goes negative (bench/device-latency.md round 5 printed one).
  // Read VAL twice around the pending bit: a reload between the two reads is retried; a pending
  // exception seen between them means VAL already reloaded (unless it still reads 0), and that
  // wrap is counted here.
  uint32_t wraps, val, again;
  bool pending;
  do {
    wraps = systick_wraps;
    val = *kSysTickVal;
    pending = (*kScbIcsr & kIcsrPendStSet) != 0;
    again = *kSysTickVal;
  } while (wraps != systick_wraps || again > val);
  if (pending && val != 0) ++wraps;  // VAL 0 with the exception pending: not reloaded yet
  return static_cast<uint64_t>(wraps) * (kSysTickReload + 1u) + (kSysTickReload - val);
}

double insnPerTick() { return insn_per_tick; }

void print(const char* s) { semihost(0x04, s); }

void exitQemu(int code) {
  const uint32_t block[2] = {0x20026u, static_cast<uint32_t>(code)};  // ApplicationExit
  semihost(0x20, block);                                              // SYS_EXIT_EXTENDED
  for (;;) {
  }
}

int openRead(const char* path) {
  const uint32_t block[3] = {reinterpret_cast<uint32_t>(path), 1u /* "rb" */, static_cast<uint32_t>(strlen(path))};
  return semihost(0x01, block);  // SYS_OPEN
}

size_t read(int handle, void* out, size_t len) {
  const uint32_t block[3] = {static_cast<uint32_t>(handle), reinterpret_cast<uint32_t>(out),
                             static_cast<uint32_t>(len)};
  const int not_read = semihost(0x06, block);  // SYS_READ: returns the bytes NOT read
  return not_read < 0 ? 0 : len - static_cast<size_t>(not_read);
}

int openWrite(const char* path) {
  const uint32_t block[3] = {reinterpret_cast<uint32_t>(path), 5u /* "wb" */, static_cast<uint32_t>(strlen(path))};
  return semihost(0x01, block);  // SYS_OPEN
}

bool write(int handle, const void* data, size_t len) {
  const uint32_t block[3] = {static_cast<uint32_t>(handle), reinterpret_cast<uint32_t>(data),
                             static_cast<uint32_t>(len)};
  return semihost(0x05, block) == 0;  // SYS_WRITE: returns the bytes NOT written
}

void close(int handle) {
  const uint32_t block[1] = {static_cast<uint32_t>(handle)};
  semihost(0x02, block);  // SYS_CLOSE
}

}  // namespace qemu

// ----- start-up -----
extern "C" {
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _sstack, _estack;

namespace {
constexpr uint32_t kStackPaint = 0x5AC4DA7Au;

// Every stack word below the current one gets the paint (a few words of margin for this frame).
__attribute__((noinline)) void paintStack() {
  uint32_t* sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (uint32_t* w = &_sstack; w < sp - 16; ++w) *w = kStackPaint;
}
}  // namespace

}  // extern "C"

namespace qemu {
uint32_t stackSizeBytes() {
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(&_estack) - reinterpret_cast<uintptr_t>(&_sstack));
}
uint32_t stackMaxBytes() {
  const uint32_t* w = &_sstack;
  while (w < &_estack && *w == kStackPaint) ++w;
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(&_estack) - reinterpret_cast<uintptr_t>(w));
}
}  // namespace qemu

extern "C" {
extern void (*__preinit_array_start[])(void);
extern void (*__preinit_array_end[])(void);
extern void (*__init_array_start[])(void);
extern void (*__init_array_end[])(void);

void SysTick_Handler() { qemu::onSysTick(); }

[[noreturn]] void Reset_Handler() {
  // The FPU first: the core's float code must not fault.
  volatile uint32_t* const cpacr = reinterpret_cast<volatile uint32_t*>(0xE000ED88);
  *cpacr |= 0xFu << 20;
  __asm__ volatile("dsb\n isb" ::: "memory");
  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  paintStack();
  for (auto* f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto* f = __init_array_start; f < __init_array_end; ++f) (*f)();
  main();
  for (;;) {
  }
}

// A fault (an overflowed stack's wild pointer, say) reports itself and ends the run: spinning here
// left the bench waiting on a QEMU that would never answer. The stacked frame's pc is the
// faulting instruction (arm-none-eabi-addr2line -e the .elf), cfsr/bfar why and where.
extern "C" void reportFault(const uint32_t* frame) {
  const uint32_t vect = *reinterpret_cast<volatile uint32_t*>(0xE000ED04) & 0x1FFu;
  const uint32_t cfsr = *reinterpret_cast<volatile uint32_t*>(0xE000ED28);
  const uint32_t bfar = *reinterpret_cast<volatile uint32_t*>(0xE000ED38);
  char line[200];
  snprintf(line, sizeof line,
           "{\"error\":\"fault\",\"exception\":%lu,\"pc\":\"0x%08lx\",\"lr\":\"0x%08lx\","
           "\"cfsr\":\"0x%08lx\",\"bfar\":\"0x%08lx\",\"stack_max_bytes\":%lu}\n",
           static_cast<unsigned long>(vect), static_cast<unsigned long>(frame[6]),
           static_cast<unsigned long>(frame[5]), static_cast<unsigned long>(cfsr),
           static_cast<unsigned long>(bfar), static_cast<unsigned long>(qemu::stackMaxBytes()));
  qemu::print(line);
  qemu::exitQemu(3);
}

// The exception frame is on whichever stack was in use (EXC_RETURN bit 2).
__attribute__((naked)) void Default_Handler() {
  __asm__ volatile(
      "tst lr, #4\n"
      "ite eq\n"
      "mrseq r0, msp\n"
      "mrsne r0, psp\n"
      "b reportFault\n");
}

__attribute__((section(".isr_vector"), used)) void (*const kVectors[16])() = {
    reinterpret_cast<void (*)()>(&_estack), Reset_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, nullptr, nullptr, nullptr, nullptr,
    Default_Handler, Default_Handler, nullptr, Default_Handler, SysTick_Handler,
};
}
