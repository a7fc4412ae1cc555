// A TCP relay in front of the server that counts every byte the server sends the browser
// (headers, bodies, the service worker's own fetches): "bytes on the wire" as the network sees
// them, whatever the browser's caches or DevTools report.
import { connect, createServer, type Server, type Socket } from "node:net";

export class ByteCounter {
  private server: Server | null = null;
  private sockets = new Set<Socket>();
  /** Bytes from the server to the browser since start (or the last reset). */
  toBrowser = 0;
  toServer = 0;
  lastByteAt = Date.now();
  port = 0;

  constructor(private readonly targetPort: number) {}

  get base(): string {
    return `http://127.0.0.1:${this.port}`;
  }

  async start(): Promise<void> {
    this.server = createServer((client) => {
      const upstream = connect(this.targetPort, "127.0.0.1");
      this.sockets.add(client).add(upstream);
      upstream.on("data", (chunk: Buffer) => {
        this.toBrowser += chunk.length;
        this.lastByteAt = Date.now();
      });
      client.on("data", (chunk: Buffer) => {
        this.toServer += chunk.length;
        this.lastByteAt = Date.now();
      });
      client.pipe(upstream).pipe(client);
      const end = () => {
        client.destroy();
        upstream.destroy();
        this.sockets.delete(client);
        this.sockets.delete(upstream);
      };
      client.on("error", end).on("close", end);
      upstream.on("error", end).on("close", end);
    });
    await new Promise<void>((res) => this.server!.listen(0, "127.0.0.1", () => res()));
    const address = this.server.address();
    this.port = typeof address === "object" && address ? address.port : 0;
  }

  reset(): void {
    this.toBrowser = 0;
    this.toServer = 0;
    this.lastByteAt = Date.now();
  }

  /** Resolves once no byte has moved for `quiet_ms` (the page and its service worker are done). */
  async idle(quiet_ms = 800, timeout_ms = 30_000): Promise<void> {
    const deadline = Date.now() + timeout_ms;
    while (Date.now() - this.lastByteAt < quiet_ms) {
      if (Date.now() > deadline) throw new Error(`network still busy after ${timeout_ms} ms`);
      await new Promise((r) => setTimeout(r, 50));
    }
  }

  async stop(): Promise<void> {
    this.sockets.forEach((s) => s.destroy());
    await new Promise<void>((res) => (this.server ? this.server.close(() => res()) : res()));
  }
}
