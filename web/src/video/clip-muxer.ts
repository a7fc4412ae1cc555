// A cut clip's encoded chunks into a file, by mediabunny (no re-encoding): MP4 with the index
// at the front for H.264 (so a <video> can seek by range request before it has the whole
// file), WebM for VP8. The clip's time 0 is its first chunk.
import { BufferTarget, EncodedPacket, EncodedVideoPacketSource, Mp4OutputFormat, Output, WebMOutputFormat } from "mediabunny";
import type { CutClip } from "./camera-recorder";

export interface MuxedClip {
  bytes: Uint8Array;
  content_type: "video/mp4" | "video/webm";
  duration_s: number;
}

export async function muxClip(clip: CutClip): Promise<MuxedClip> {
  const mp4 = clip.codec === "avc";
  const output = new Output({
    format: mp4 ? new Mp4OutputFormat({ fastStart: "in-memory" }) : new WebMOutputFormat(),
    target: new BufferTarget(),
  });
  const source = new EncodedVideoPacketSource(clip.codec);
  output.addVideoTrack(source, { frameRate: clip.frame_rate_hz });
  await output.start();
  const t0 = clip.chunks[0]!.timestamp_us;
  let end_us = 0;
  for (let i = 0; i < clip.chunks.length; i++) {
    const c = clip.chunks[i]!;
    const packet = new EncodedPacket(c.data, c.key ? "key" : "delta", (c.timestamp_us - t0) / 1e6, c.duration_us / 1e6);
    await source.add(packet, i === 0 ? { decoderConfig: clip.decoderConfig } : undefined);
    end_us = Math.max(end_us, c.timestamp_us - t0 + c.duration_us);
  }
  await output.finalize();
  const buffer = output.target.buffer;
  if (!buffer) throw new Error("the muxer produced no bytes");
  return { bytes: new Uint8Array(buffer), content_type: mp4 ? "video/mp4" : "video/webm", duration_s: end_us / 1e6 };
}
