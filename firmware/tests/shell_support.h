// For the tests that run the Python reference and the device simulator as programs and compare
// the JSON lines they print (detect_crosscheck_test, device_continuous_test).
#pragma once

#include <math.h>
#include <stdio.h>
#include <sys/wait.h>

#include <regex>
#include <string>

namespace moladis {
namespace testing {

// Runs `command` through the shell; its stdout in *out, its exit status returned (-1 if it
// could not run or did not exit).
inline int run(const std::string& command, std::string* out) {
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  out->clear();
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out->append(buf, n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The number after `"key":` in one JSON line, NaN when the key is absent.
inline double number(const std::string& line, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(line, m, std::regex("\"" + key + "\": ?(-?[0-9.eE+-]+)"))) return NAN;
  return std::stod(m[1]);
}

}  // namespace testing
}  // namespace moladis
