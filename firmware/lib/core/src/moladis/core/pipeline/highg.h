// kinematics/highg.py on the device (issue 22, item 4): the add-on's window (highg.h, 5 ms means
// at 200 Hz) resampled to the IMU's times as frames/highg.py does (linear, the header's mounting
// rotation applied, nothing outside the window), aligned to the IMU (imu ~= A h + c - rigid r: a
// rotation A found from the data by Kabsch, an offset c and a lever arm r, 8 alternations from
// A = I on every usable row) and fused: where the IMU clipped (and 2 samples either side) the
// aligned add-on alone, elsewhere in its window an inverse-variance blend, outside it the IMU.
//
// Memory: no per-sample buffer. The alignment's least squares needs only sums over the usable
// rows (HighgSums: 71 doubles on the stack), the 4-chunk residual a second pass, and the fused
// force is written in place into scratch.vec (pipeline/memory.h overlay 1c); every pass reads
// the add-on from the slot's ring.
#pragma once

#include <stdint.h>

#include "moladis/core/capture_store.h"
#include "moladis/core/pipeline/capture.h"
#include "moladis/core/pipeline/clipping.h"
#include "moladis/core/pipeline/orientation.h"

namespace moladis {
namespace core {
namespace pipeline {

// What the add-on stage found (highg.py Fused / HighgAlignment), for the interval and the header.
struct HighgFit {
  bool aligned;            // an alignment ran (enough pairs, the add-on measured every clip)
  bool misaligned;         // its residual says the mounting moved: flag highg_misaligned, IMU alone
  bool fused;              // scratch.vec holds the fused force (policy rule 1)
  float residual_g;        // RMS per axis of what the alignment leaves, over the usable rows
  float matrix[9];         // A, row-major: imu ~= A h + offset - rigid lever (h: header-rotated)
  float offset_g[3];
  float lever_m[3];        // the add-on's position relative to the IMU, IMU frame
  float mounting[9];       // A . R_header: v_imu = M v_addon, the mounting the data says
  float rotation_deg;      // the angle of A (how far the data moved the header's rotation)
  float sigma_imu_g;       // each part's noise on the opening still (the add-on's after alignment)
  float sigma_highg_g;
  float noise_mps;         // highg.noise_half_width_mps: the fused measurement's random walk + bias
  uint32_t pairs;          // usable rows
};

// The add-on as frames/highg.py highg_on_imu_times gives it: g, in the IMU's axes (the header's
// rotation_ppm applied), linear between its samples, at IMU times stepped forwards.
class HighgOnImu {
 public:
  explicit HighgOnImu(const CaptureSlot& slot);
  void reset() { j_ = 0; }
  uint32_t count() const { return count_; }
  // At `t_us` after raw sample 0 (non-decreasing between resets): false where the add-on did
  // not record (more than one of its periods outside its first and last sample).
  bool at(double t_us, float out_g[3]);

 private:
  double timeUs(uint32_t j) const;
  void countsAt(uint32_t j, double out[3]) const;

  const CaptureSlot& slot_;
  uint32_t count_ = 0;
  uint32_t per_frame_ = 1;
  double period_us_ = 0.0;
  double scale_g_ = 0.0;
  double rotation_[9];
  uint32_t j_ = 0;
};

// highg.fuse + HighgFusion: after detectClipping (scratch.clipped, scratch.vec the calibrated
// accelerometer) and openingStill (c.gyro_bias_dps; the opening still is [0, first_end), the
// still bits set). When `out->fused`, scratch.vec holds the fused force; otherwise it is unchanged.
void fuseHighg(Capture& c, const CaptureSlot& slot, uint32_t first_end, HighgFit* out);

// highg.scale_doubt_mps after the trajectory (scratch.vec the velocity, `peak` its peak): how far
// the peak moves for SCALE_Z sigma of the add-on's sensitivity error on each axis it alone measured.
void highgScaleDoubt(Capture& c, const CaptureSlot& slot, const HighgFit& fit, OrientationTrack& track, float peak,
                     float* down_mps, float* up_mps);

}  // namespace pipeline
}  // namespace core
}  // namespace moladis
