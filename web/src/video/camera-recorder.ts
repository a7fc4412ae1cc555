// Continuous camera recording for the capture page (issue 21).
//
// Why WebCodecs and not MediaRecorder: a clip must start at a chosen instant, and each frame's
// time must be known to the millisecond. MediaRecorder gives blobs whose cut points and
// timestamps the page does not control (a restarted recorder starts late by an unknown
// start-up time and its first frame may not be a keyframe). Here every camera frame is read
// with its own capture timestamp (MediaStreamTrackProcessor), encoded with a keyframe every
// second, and the encoded chunks are kept in a ring of the last RING_S seconds; a throw's
// clip is cut from that ring at a keyframe and muxed by mediabunny (clip-muxer.ts). Nothing
// is re-encoded, so cutting costs milliseconds and the phone records without a pause.
import { FrameClock } from "./clock-tie";
import { selectChunks } from "./clip-window";

/** Seconds of encoded video kept: a device capture (6 s) + processing + transfer + margin. */
export const RING_S = 30;
export const KEYFRAME_INTERVAL_US = 1_000_000;

export interface RecordedChunk {
  data: Uint8Array;
  key: boolean;
  timestamp_us: number;
  duration_us: number;
  perf_ms: number;
}

export interface CutClip {
  chunks: RecordedChunk[];
  decoderConfig: VideoDecoderConfig;
  codec: "avc" | "vp8";
  width: number;
  height: number;
  frame_rate_hz: number;
  /** performance.now() of the first chunk (the clip's time 0). */
  start_perf_ms: number;
}

export type CameraErrorCode = "unsupported" | "denied" | "no-camera" | "failed";

export class CameraError extends Error {
  constructor(readonly code: CameraErrorCode, message: string, options?: { cause?: unknown }) {
    super(message, options);
    this.name = "CameraError";
  }
}

interface TrackProcessor {
  readable: ReadableStream<VideoFrame>;
}
declare const MediaStreamTrackProcessor: { new (init: { track: MediaStreamTrack }): TrackProcessor } | undefined;

/** H.264 in MP4 plays everywhere (Safari too); VP8 in WebM is what every Chromium encodes. */
const CODECS: { codec: "avc" | "vp8"; string: string }[] = [
  { codec: "avc", string: "avc1.42E01F" },
  { codec: "vp8", string: "vp8" },
];

export function recordingSupported(): boolean {
  return typeof VideoEncoder !== "undefined" && typeof MediaStreamTrackProcessor !== "undefined" && !!navigator.mediaDevices?.getUserMedia;
}

export interface CameraChoice {
  /** A deviceId from enumerateDevices, or a facing mode (the rear camera by default). */
  deviceId?: string;
  facingMode?: "environment" | "user";
}

export async function listCameras(): Promise<MediaDeviceInfo[]> {
  if (!navigator.mediaDevices?.enumerateDevices) return [];
  return (await navigator.mediaDevices.enumerateDevices()).filter((d) => d.kind === "videoinput");
}

async function openCamera(choice: CameraChoice): Promise<MediaStream> {
  if (!navigator.mediaDevices?.getUserMedia) throw new CameraError("unsupported", "This browser cannot use a camera here (it needs https or localhost).");
  const video: MediaTrackConstraints = {
    // The highest frame rate the phone offers up to 60 fps, at 720p or what it gives.
    frameRate: { ideal: 60, max: 60 },
    width: { ideal: 1280 },
    height: { ideal: 720 },
    ...(choice.deviceId ? { deviceId: { exact: choice.deviceId } } : { facingMode: { ideal: choice.facingMode ?? "environment" } }),
  };
  try {
    return await navigator.mediaDevices.getUserMedia({ video, audio: false });
  } catch (error) {
    const name = (error as DOMException).name;
    if (name === "NotAllowedError" || name === "SecurityError") throw new CameraError("denied", "Camera permission was refused: throws are still captured, without video.", { cause: error });
    if (name === "NotFoundError" || name === "OverconstrainedError") throw new CameraError("no-camera", "No camera found: throws are still captured, without video.", { cause: error });
    throw new CameraError("failed", `The camera did not start (${name}: ${(error as Error).message}).`, { cause: error });
  }
}

async function pickCodec(width: number, height: number, fps: number): Promise<{ codec: "avc" | "vp8"; config: VideoEncoderConfig }> {
  // ~0.1 bit per pixel per frame: 2.8 Mbit/s at 720p30, enough to see the hand at release.
  const bitrate = Math.round(Math.min(8e6, Math.max(5e5, width * height * fps * 0.1)));
  for (const c of CODECS) {
    const config: VideoEncoderConfig = {
      codec: c.string, width, height, bitrate, framerate: fps,
      ...(c.codec === "avc" ? { avc: { format: "avc" } } : {}),
    } as VideoEncoderConfig;
    try {
      const support = await VideoEncoder.isConfigSupported(config);
      if (support.supported) return { codec: c.codec, config };
    } catch {
      // a codec string this browser does not know: try the next
    }
  }
  throw new CameraError("unsupported", `This browser encodes none of ${CODECS.map((c) => c.string).join(", ")} at ${width}x${height}.`);
}

export class CameraRecorder {
  readonly clock = new FrameClock();
  private readonly ring: RecordedChunk[] = [];
  private encoder: VideoEncoder | null = null;
  private decoderConfig: VideoDecoderConfig | null = null;
  private lastKey_us = -Infinity;
  private stopped = false;
  private reader: ReadableStreamDefaultReader<VideoFrame> | null = null;
  /** Frames dropped because the encoder fell behind (a slow phone). */
  dropped = 0;
  frames = 0;
  private error: Error | null = null;

  private constructor(
    readonly stream: MediaStream,
    readonly codec: "avc" | "vp8",
    private readonly config: VideoEncoderConfig,
    readonly frame_rate_hz: number,
  ) {}

  static async start(choice: CameraChoice = {}): Promise<CameraRecorder> {
    if (!recordingSupported()) throw new CameraError("unsupported", "This browser cannot record video here (no WebCodecs): throws are still captured, without video.");
    const stream = await openCamera(choice);
    const track = stream.getVideoTracks()[0]!;
    const s = track.getSettings();
    const width = s.width ?? 1280;
    const height = s.height ?? 720;
    const fps = s.frameRate ?? 30;
    try {
      const { codec, config } = await pickCodec(width, height, fps);
      const recorder = new CameraRecorder(stream, codec, config, fps);
      recorder.run(track);
      return recorder;
    } catch (error) {
      stream.getTracks().forEach((t) => t.stop());
      throw error;
    }
  }

  get width(): number {
    return this.config.width;
  }
  get height(): number {
    return this.config.height;
  }
  get failure(): Error | null {
    return this.error;
  }

  private run(track: MediaStreamTrack): void {
    this.encoder = new VideoEncoder({
      output: (chunk, meta) => this.onChunk(chunk, meta),
      error: (e) => {
        this.error = e;
      },
    });
    this.encoder.configure(this.config);
    const processor = new MediaStreamTrackProcessor!({ track });
    this.reader = processor.readable.getReader();
    void this.pump();
  }

  private async pump(): Promise<void> {
    const reader = this.reader!;
    while (!this.stopped) {
      const { value: frame, done } = await reader.read();
      if (done || !frame) break;
      const arrival = performance.now();
      this.clock.observe(frame.timestamp, arrival);
      this.frames++;
      const encoder = this.encoder;
      if (!encoder || encoder.state !== "configured" || encoder.encodeQueueSize > 4) {
        this.dropped += encoder ? 1 : 0;
        frame.close();
        continue;
      }
      const key = frame.timestamp - this.lastKey_us >= KEYFRAME_INTERVAL_US;
      if (key) this.lastKey_us = frame.timestamp;
      encoder.encode(frame, { keyFrame: key });
      frame.close();
    }
  }

  private onChunk(chunk: EncodedVideoChunk, meta?: EncodedVideoChunkMetadata): void {
    if (meta?.decoderConfig) this.decoderConfig = meta.decoderConfig;
    const data = new Uint8Array(chunk.byteLength);
    chunk.copyTo(data);
    this.ring.push({
      data, key: chunk.type === "key", timestamp_us: chunk.timestamp, duration_us: chunk.duration ?? Math.round(1e6 / this.frame_rate_hz),
      perf_ms: this.clock.perf_ms(chunk.timestamp),
    });
    // Drop whole GOPs from the front once the ring holds more than RING_S seconds.
    const newest = chunk.timestamp;
    while (this.ring.length > 1 && newest - this.ring[0]!.timestamp_us > RING_S * 1e6) {
      let next = 1;
      while (next < this.ring.length && !this.ring[next]!.key) next++;
      if (next >= this.ring.length || newest - this.ring[next]!.timestamp_us < RING_S * 1e6 * 0.5) break;
      this.ring.splice(0, next);
    }
  }

  /** performance.now() of the newest frame encoded so far (-Infinity before any). */
  get newest_perf_ms(): number {
    return this.ring.length ? this.ring[this.ring.length - 1]!.perf_ms : -Infinity;
  }

  /** The recorded part [from, to] (performance.now() ms), waiting up to `wait_ms` for frames
   * past `to`. Null when the ring holds nothing of it (the throw is older than the ring). */
  async cut(from_perf_ms: number, to_perf_ms: number, wait_ms = 4000): Promise<CutClip | null> {
    const deadline = performance.now() + wait_ms;
    while (this.newest_perf_ms < to_perf_ms && performance.now() < deadline && !this.stopped) {
      await new Promise((r) => setTimeout(r, 50));
    }
    // Every chunk placed with the clock as it stands now: its offset only gets better (a frame
    // delivered faster than all before lowers it), and one clip must use one offset.
    for (const c of this.ring) c.perf_ms = this.clock.perf_ms(c.timestamp_us);
    const range = selectChunks(this.ring, from_perf_ms, to_perf_ms);
    if (!range || !this.decoderConfig) return null;
    const chunks = this.ring.slice(range[0], range[1] + 1);
    return {
      chunks, decoderConfig: this.decoderConfig, codec: this.codec, width: this.width, height: this.height,
      frame_rate_hz: this.frame_rate_hz, start_perf_ms: chunks[0]!.perf_ms,
    };
  }

  stop(): void {
    this.stopped = true;
    void this.reader?.cancel().catch(() => {});
    this.stream.getTracks().forEach((t) => t.stop());
    if (this.encoder && this.encoder.state !== "closed") this.encoder.close();
    this.encoder = null;
    this.ring.length = 0;
  }
}
