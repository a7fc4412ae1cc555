// Signed captures on the device (issue 24 row 11, SPEC 13): the secret set_secret gave it and
// the Signature of each held capture. Device calls it at four points (set_secret, processing,
// opening a transfer, restoring from the vault); the HMAC is frame_spec's (signature.h).
//
// The secret lives in RAM: after a power cycle the device signs nothing until the coach binds it
// again (its captures are then stored unverified). Keeping it across resets needs a slot of the
// flash the vault manages (firmware/README.md, "Signed captures").
#pragma once

#include <stdint.h>

#include "moladis/core/capture_store.h"
#include "moladis/frame_spec/session_encoder.h"
#include "moladis/frame_spec/signature.h"

namespace moladis {
namespace core {

class CaptureSigner {
 public:
  // set_secret: key_id 0 forgets the secret (the device stops signing).
  void setKey(uint32_t key_id, const uint8_t secret[frame_spec::kDeviceSecretBytes]);
  bool hasKey() const { return key_id_ != 0; }
  uint32_t keyId() const { return key_id_; }

  // Before the CRC pass of a new capture in store slot `index`: with a key, sets the header's
  // signed flag and computes the HMAC over its stream; returns the Signature the encoders of
  // this capture must carry, or nullptr (no key: the header stays unsigned).
  const frame_spec::Signature* sign(uint32_t index, frame_spec::SessionHeader* header,
                                    const frame_spec::SampleSource& source);
  // The Signature of the capture in slot `index`, nullptr when its header is not signed.
  const frame_spec::Signature* signatureFor(uint32_t index, const frame_spec::SessionHeader& header) const;

  // A capture back from the vault has no Signature in RAM: it is sent unsigned (flag cleared,
  // CRC recomputed, what an ACK must repeat). False when the capture cannot be encoded.
  static bool unsignRestored(CaptureSlot* slot);

 private:
  uint32_t key_id_ = 0;
  uint8_t secret_[frame_spec::kDeviceSecretBytes] = {};
  frame_spec::Signature signatures_[kCaptureSlots] = {};
};

}  // namespace core
}  // namespace moladis
