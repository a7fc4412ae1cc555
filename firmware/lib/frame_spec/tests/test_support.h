// Shared helpers of frame_spec_tests: files of shared/frame_spec, vectors, a test session.
#pragma once

#include <string>
#include <vector>

#include "moladis/frame_spec/host/codec.h"
#include "moladis/frame_spec/host/json.h"

namespace moladis {
namespace frame_spec {
namespace test {

// Path of a file under shared/frame_spec (CMake passes the directory).
std::string specPath(const std::string& relative);

// Reads a whole file; false when it cannot be opened.
bool readFile(const std::string& path, std::string* out);

// Parses a JSON file, failing the current test (ADD_FAILURE) when missing or malformed.
bool loadJson(const std::string& path, host::Json* out);

struct Vector {
  std::string name;
  std::string kind;
  bool roundtrip = false;
  std::string hex;
  std::string expect_line;
  host::Json expect;
};

// The names vectors/index.json lists; an error text when the index is missing or malformed.
bool loadVectorNames(std::vector<std::string>* out, std::string* error);

// One vector file; an error text when it is missing or lacks a key.
bool loadVector(const std::string& name, Vector* out, std::string* error);

// Every vector the index lists; an error text when any is missing.
bool loadVectors(std::vector<Vector>* out, std::string* error);

// A synthetic capture: `samples` raw samples at 476 Hz (dt 2100 us with jitter), magnetometer
// optional, a trajectory every `stride` samples. Deterministic for a seed.
host::Session makeSession(uint32_t samples, bool mag, uint8_t stride, uint32_t seed);

}  // namespace test
}  // namespace frame_spec
}  // namespace moladis
