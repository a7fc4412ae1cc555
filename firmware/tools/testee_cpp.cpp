// Conformance testee (SPEC section 10) over the C++ codec: one input line on stdin, one
// canonical JSON line on stdout. `--encode`: each line {"session":S,"chunk_bytes":N} gives
// the hex capture log the canonical encoder writes.
#include <stdio.h>
#include <string.h>

#include <iostream>
#include <string>

#include "moladis/frame_spec/host/codec.h"

int main(int argc, char** argv) {
  bool encode = false;
  for (int i = 1; i < argc; ++i) {
    if (strcmp(argv[i], "--encode") == 0) {
      encode = true;
    } else {
      fprintf(stderr, "usage: %s [--encode] < lines\nunknown argument: %s\n", argv[0], argv[i]);
      return 2;
    }
  }
  std::ios::sync_with_stdio(false);
  std::string line;
  std::string out;
  while (std::getline(std::cin, line)) {
    namespace host = moladis::frame_spec::host;
    out += encode ? host::testeeEncode(line) : host::testeeAnswer(line);
    out += '\n';
    // Write in big blocks for speed, but never sit on answers while waiting for input, so a
    // runner that talks line by line does not deadlock.
    if (out.size() > (1u << 16) || std::cin.rdbuf()->in_avail() <= 0) {
      fwrite(out.data(), 1, out.size(), stdout);
      fflush(stdout);
      out.clear();
    }
  }
  fwrite(out.data(), 1, out.size(), stdout);
  fflush(stdout);
  return 0;
}
