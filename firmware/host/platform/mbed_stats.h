// Host stand-in: mbed's heap statistics (mbed-os platform/include/platform/mbed_stats.h, as in
// ArduinoCore-mbed). Declarations only.
#pragma once

#include <stdint.h>

typedef struct {
  uint32_t current_size;
  uint32_t max_size;
  uint32_t total_size;
  uint32_t reserved_size;
  uint32_t alloc_cnt;
  uint32_t alloc_fail_cnt;
  uint32_t overhead_size;
} mbed_stats_heap_t;

extern "C" void mbed_stats_heap_get(mbed_stats_heap_t* stats);
