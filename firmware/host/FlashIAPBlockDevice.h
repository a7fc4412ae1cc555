// Host stand-in: mbed's FlashIAPBlockDevice (mbed-os storage/blockdevice/COMPONENT_FLASHIAP,
// as in ArduinoCore-mbed). Declarations only.
#pragma once

#include <stdint.h>

namespace mbed {
typedef uint64_t bd_addr_t;
typedef uint64_t bd_size_t;
}  // namespace mbed

// drivers/FlashIAP.h derives it from the linker's __etext and .data symbols.
uint32_t hostFlashImageEnd();
#define FLASHIAP_APP_ROM_END_ADDR (hostFlashImageEnd())

class FlashIAPBlockDevice {
 public:
  FlashIAPBlockDevice(uint32_t address, uint32_t size);
  virtual ~FlashIAPBlockDevice();
  virtual int init();
  virtual int deinit();
  virtual int read(void* buffer, mbed::bd_addr_t addr, mbed::bd_size_t size);
  virtual int program(const void* buffer, mbed::bd_addr_t addr, mbed::bd_size_t size);
  virtual int erase(mbed::bd_addr_t addr, mbed::bd_size_t size);
  virtual mbed::bd_size_t get_program_size() const;
  virtual mbed::bd_size_t get_erase_size() const;
};
