// A small JSON reader and canonical writer for host tools and tests (never on the device).
// Canonical = SPEC section 9: keys sorted by code point, no whitespace, integers in full.
#pragma once

#include <stdint.h>

#include <string>
#include <utility>
#include <vector>

namespace moladis {
namespace frame_spec {
namespace host {

struct Json {
  enum class Kind { Null, Bool, Int, Number, String, Array, Object };

  Kind kind = Kind::Null;
  bool boolean = false;
  bool negative = false;          // Int: sign and magnitude, so all of u64 and i64 fit
  uint64_t magnitude = 0;
  std::string text;               // String: the value; Number: the literal (floats, huge ints)
  std::vector<Json> items;        // Array
  std::vector<std::pair<std::string, Json>> members;  // Object, in input order

  const Json* find(const std::string& key) const;
  bool isInt() const { return kind == Kind::Int; }
  // The Int's value when it lies in [min, max].
  bool toInt64(int64_t min, int64_t max, int64_t* out) const;
  bool toUint64(uint64_t max, uint64_t* out) const;

  static Json makeInt(int64_t v);
  static Json makeUint(uint64_t v);
  static Json makeString(std::string s);
  static Json makeBool(bool b);
};

// Parses exactly one JSON value (surrounding whitespace allowed). On failure returns false
// and says what was expected and what arrived in `error`.
bool jsonParse(const std::string& text, Json* out, std::string* error);

// Appends the canonical form of `value`.
void jsonWriteCanonical(const Json& value, std::string* out);
std::string jsonCanonical(const Json& value);

// Appends a decimal integer / a JSON string literal (ASCII escapes as Python writes them).
void appendInt(std::string* out, int64_t v);
void appendUint(std::string* out, uint64_t v);
void appendString(std::string* out, const std::string& s);

}  // namespace host
}  // namespace frame_spec
}  // namespace moladis
