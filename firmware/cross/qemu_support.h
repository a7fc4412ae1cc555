// What the two bare-metal measuring images (baremetal_main.cpp: one button capture;
// baremetal_continuous.cpp: continuous mode over a session) share under QEMU: the start-up code
// and vector table, an instruction counter built on SysTick, and ARM semihosting for output,
// the session file and the exit code. On a real board semihosting would trap: measuring only.
#pragma once

#include <stddef.h>
#include <stdint.h>

namespace qemu {

// Starts SysTick and measures how many instructions one tick is under -icount (a known loop of
// 2,000,000 instructions), so counts are converted with a measured factor, not an assumed one.
void startCounter();
uint64_t ticks();                   // monotonic, SysTick periods since startCounter()
double insnPerTick();
inline unsigned long insn(uint64_t ticks_elapsed) {
  return static_cast<unsigned long>(static_cast<double>(ticks_elapsed) * insnPerTick() + 0.5);
}

void onSysTick();                  // the SysTick handler's one job
void print(const char* s);          // SYS_WRITE0 to QEMU's stdout
[[noreturn]] void exitQemu(int code);
// A host file (QEMU's working directory), read-only binary: handle, or -1.
int openRead(const char* path);
// Reads up to len bytes; returns how many were read (0 at the end).
size_t read(int handle, void* out, size_t len);
void close(int handle);
// A host file created (or truncated) for writing, binary: handle, or -1.
int openWrite(const char* path);
// Writes len bytes; false when the host wrote fewer.
bool write(int handle, const void* data, size_t len);

// The deepest the stack has reached since start-up, bytes (Reset_Handler paints the stack; the
// first word no longer holding the paint marks the depth), and the stack's size. A run whose
// depth reaches the size overflowed into the statics below the stack (nrf52840.ld).
uint32_t stackMaxBytes();
uint32_t stackSizeBytes();

}  // namespace qemu

int main();
