#include "moladis/core/capture_signer.h"

#include <string.h>

namespace moladis {
namespace core {

using frame_spec::kFlagSigned;
using frame_spec::SessionEncoder;
using frame_spec::Signature;

void CaptureSigner::setKey(uint32_t key_id, const uint8_t secret[frame_spec::kDeviceSecretBytes]) {
  key_id_ = key_id;
  if (key_id == 0) {
    memset(secret_, 0, sizeof secret_);
  } else {
    memcpy(secret_, secret, sizeof secret_);
  }
}

const Signature* CaptureSigner::sign(uint32_t index, frame_spec::SessionHeader* header,
                                     const frame_spec::SampleSource& source) {
  if (index >= kCaptureSlots) return nullptr;
  header->flags = static_cast<uint8_t>(header->flags & ~kFlagSigned);
  if (!hasKey()) return nullptr;
  header->flags = static_cast<uint8_t>(header->flags | kFlagSigned);
  Signature& sig = signatures_[index];
  sig.key_id = key_id_;
  // The signed bytes end before the Signature frame, so an encoder without it can read them.
  const SessionEncoder signer(*header, source, frame_spec::kChunkBytesMax);
  if (!frame_spec::signEncoderStream(signer, secret_, sig.hmac)) {
    header->flags = static_cast<uint8_t>(header->flags & ~kFlagSigned);
    return nullptr;
  }
  return &sig;
}

const Signature* CaptureSigner::signatureFor(uint32_t index, const frame_spec::SessionHeader& header) const {
  if (index >= kCaptureSlots || !header.isSigned()) return nullptr;
  return &signatures_[index];
}

bool CaptureSigner::unsignRestored(CaptureSlot* slot) {
  if (!slot->header.isSigned()) return true;
  slot->header.flags = static_cast<uint8_t>(slot->header.flags & ~kFlagSigned);
  SessionEncoder hasher(slot->header, *slot, frame_spec::kChunkBytesMax);
  if (!hasher.begin().ok()) return false;
  slot->crc32 = hasher.crc32();
  return true;
}

}  // namespace core
}  // namespace moladis
