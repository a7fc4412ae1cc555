/**
 * Conformance testee (SPEC §10): one hex line in, one canonical JSON line out, streamed.
 * With --encode, each line is {"session":...,"chunk_bytes":N} and the answer is the hex log.
 * Bundled to build/testee-ts.mjs; run through tests/conformance/testee-ts.
 */

import { answerDecode, answerEncode } from "./conformance.js";

function main(): void {
  const answer = process.argv.includes("--encode") ? answerEncode : answerDecode;
  let pending = "";
  process.stdin.setEncoding("latin1");
  process.stdin.on("data", (chunk: string) => {
    pending += chunk;
    let start = 0;
    let nl: number;
    let out = "";
    while ((nl = pending.indexOf("\n", start)) >= 0) {
      out += answer(pending.slice(start, nl)) + "\n";
      start = nl + 1;
    }
    pending = pending.slice(start);
    // One write per chunk of input lines: answers stream as soon as their line is complete.
    if (out !== "") process.stdout.write(out);
  });
  process.stdin.on("end", () => {
    if (pending !== "") process.stdout.write(answer(pending) + "\n");
  });
}

main();
