// Bare-metal image that counts where the pipeline's instructions go, stage by stage, under QEMU
// (mps2-an386, a Cortex-M4F, -icount shift=0). It reads the windows baremetal_continuous.cpp
// kept (the host file `windows.bin`, each as the device's pipeline runs it) and runs
// `pipelineRun` on each with the stage scopes of moladis/core/pipeline/profile.h compiled in
// (build.sh compiles the pipeline a second time with -DMOLADIS_PIPELINE_PROFILE for this image
// only). One JSON line per window:
//   {"pass":"profile","window":N,"samples":n,"peak_speed_cmps":..,"total_insn":..,
//    "stage_insn":[...],"stage_calls":[...]}
// in the order of pipeline::Stage, after a line naming the stages. Each count is exclusive (a
// scope opened inside another is its own), less the scopes' own cost (calibrated first and
// printed): the sum is the profiled run, a little above the unprofiled pipeline_insn of
// baremetal_continuous for the same window (the bench prints both).
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "moladis/core/capture_store.h"
#include "moladis/core/pipeline.h"
#include "moladis/core/pipeline/profile.h"
#include "qemu_support.h"

namespace moladis {
namespace core {
namespace pipeline {
namespace {

constexpr int kStages = static_cast<int>(Stage::kCount);
constexpr int kDepthMax = 16;
uint64_t stage_ticks[kStages];
uint32_t stage_calls[kStages];
double charged_ticks[kStages];  // the scopes' own cost, taken out of the stage they opened in
int stack[kDepthMax];
int depth = 0;
uint64_t last = 0;
double scope_ticks = 0.0;  // one enter + leave, calibrated

void settle(uint64_t now) {
  if (depth > 0) stage_ticks[stack[depth - 1]] += now - last;
}

}  // namespace

void profileEnter(Stage stage) {
  const uint64_t now = qemu::ticks();
  settle(now);
  if (depth > 0) charged_ticks[stack[depth - 1]] += scope_ticks;
  if (depth < kDepthMax) stack[depth++] = static_cast<int>(stage);
  ++stage_calls[static_cast<int>(stage)];
  last = qemu::ticks();
}

void profileLeave() {
  settle(qemu::ticks());
  if (depth > 0) --depth;
  last = qemu::ticks();
}

void profileSwitch(Stage stage) {
  settle(qemu::ticks());
  if (depth > 0) {
    charged_ticks[stack[depth - 1]] += scope_ticks / 2.0;
    stack[depth - 1] = static_cast<int>(stage);
  }
  ++stage_calls[static_cast<int>(stage)];
  last = qemu::ticks();
}

}  // namespace pipeline
}  // namespace core
}  // namespace moladis

namespace {

using namespace moladis;
namespace pl = moladis::core::pipeline;

core::CaptureStore store;
core::PipelineScratch scratch;
char line[1024];

const char* const kStageNames[] = {"prepare",        "clipping",        "stationary",       "orientation",
                                   "highg",          "stretches",       "velocity_left",    "constraint",
                                   "accumulate",     "constrained_solve", "unconstrained",  "track_seek",
                                   "integration",    "interval",        "smooth_system",    "smooth_solve",
                                   "smooth_other",   "finalise"};
static_assert(sizeof kStageNames / sizeof kStageNames[0] == static_cast<size_t>(pl::Stage::kCount), "a name a stage");

unsigned long rounded(double v) { return v <= 0.0 ? 0ul : static_cast<unsigned long>(v + 0.5); }

// One scope inside another, many times: what a scope costs the stage around it.
void calibrate() {
  pl::scope_ticks = 0.0;
  memset(pl::stage_ticks, 0, sizeof pl::stage_ticks);
  constexpr int kScopes = 1000;
  const uint64_t t0 = qemu::ticks();
  {
    const pl::StageScope outer(pl::Stage::kPrepare);
    for (int i = 0; i < kScopes; ++i) {
      const pl::StageScope inner(pl::Stage::kFinalise);
    }
  }
  const uint64_t t1 = qemu::ticks();
  // Everything the two stages did not see is the scopes' cost.
  const uint64_t seen = pl::stage_ticks[static_cast<int>(pl::Stage::kPrepare)] +
                        pl::stage_ticks[static_cast<int>(pl::Stage::kFinalise)];
  pl::scope_ticks = static_cast<double>(pl::stage_ticks[static_cast<int>(pl::Stage::kPrepare)]) / kScopes;
  snprintf(line, sizeof line, "{\"pass\":\"profile_calibration\",\"scope_insn\":%lu,\"unseen_insn_per_scope\":%lu}\n",
           rounded(pl::scope_ticks * qemu::insnPerTick()),
           rounded(static_cast<double>(t1 - t0 - seen) / kScopes * qemu::insnPerTick()));
  qemu::print(line);
}

bool readExact(int handle, void* out, size_t len) { return qemu::read(handle, out, len) == len; }

}  // namespace

int main() {
  qemu::startCounter();
  calibrate();
  const int in = qemu::openRead("windows.bin");
  if (in < 0) {
    qemu::print("{\"error\":\"expected windows.bin (baremetal_continuous writes it) in QEMU's working directory\"}\n");
    qemu::exitQemu(2);
  }
  size_t at = snprintf(line, sizeof line, "{\"pass\":\"profile_stages\",\"names\":[");
  for (int i = 0; i < pl::kStages; ++i) {
    at += snprintf(line + at, sizeof line - at, "%s\"%s\"", i ? "," : "", kStageNames[i]);
  }
  snprintf(line + at, sizeof line - at, "]}\n");
  qemu::print(line);
  core::CaptureSlot& slot = store.slot(0);
  uint32_t windows = 0;
  for (;;) {
    char magic[4];
    uint32_t head[2], n = 0;
    if (qemu::read(in, magic, 4) != 4) break;
    if (memcmp(magic, "MLWN", 4) != 0 || !readExact(in, head, sizeof head) || head[1] != sizeof slot.header ||
        !readExact(in, &slot.header, sizeof slot.header) || !readExact(in, &n, sizeof n) || n > core::kCaptureSamples ||
        !readExact(in, slot.raw, n * sizeof(core::PackedSample))) {
      snprintf(line, sizeof line,
               "{\"error\":\"windows.bin: expected MLWN, a %lu-byte header and at most %lu samples after window %lu\"}\n",
               static_cast<unsigned long>(sizeof slot.header), static_cast<unsigned long>(core::kCaptureSamples),
               static_cast<unsigned long>(windows));
      qemu::print(line);
      qemu::exitQemu(1);
    }
    slot.sample_count = n;
    memset(pl::stage_ticks, 0, sizeof pl::stage_ticks);
    memset(pl::stage_calls, 0, sizeof pl::stage_calls);
    memset(pl::charged_ticks, 0, sizeof pl::charged_ticks);
    pl::depth = 0;
    const uint64_t t0 = qemu::ticks();
    core::pipelineRun(slot, scratch);
    const uint64_t t1 = qemu::ticks();
    ++windows;
    at = snprintf(line, sizeof line,
                  "{\"pass\":\"profile\",\"window\":%lu,\"samples\":%lu,\"peak_speed_cmps\":%lu,\"total_insn\":%lu,"
                  "\"stage_insn\":[",
                  static_cast<unsigned long>(head[0]), static_cast<unsigned long>(n),
                  rounded(static_cast<double>(slot.summary.peak_speed_mps) * 100.0), qemu::insn(t1 - t0));
    for (int i = 0; i < pl::kStages; ++i) {
      const double own = static_cast<double>(pl::stage_ticks[i]) - pl::charged_ticks[i];
      at += snprintf(line + at, sizeof line - at, "%s%lu", i ? "," : "", rounded(own * qemu::insnPerTick()));
    }
    at += snprintf(line + at, sizeof line - at, "],\"stage_calls\":[");
    for (int i = 0; i < pl::kStages; ++i) {
      at += snprintf(line + at, sizeof line - at, "%s%lu", i ? "," : "", static_cast<unsigned long>(pl::stage_calls[i]));
    }
    snprintf(line + at, sizeof line - at, "]}\n");
    qemu::print(line);
  }
  qemu::close(in);
  qemu::exitQemu(windows > 0 ? 0 : 1);
}
