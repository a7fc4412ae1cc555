#include "moladis/frame_spec/host/json.h"

#include <algorithm>
#include <charconv>
#include <cstdint>

namespace moladis {
namespace frame_spec {
namespace host {

const Json* Json::find(const std::string& key) const {
  for (const auto& m : members) {
    if (m.first == key) return &m.second;
  }
  return nullptr;
}

bool Json::toInt64(int64_t min, int64_t max, int64_t* out) const {
  if (kind != Kind::Int) return false;
  constexpr uint64_t kMinMagnitude = uint64_t{1} << 63;  // |INT64_MIN|
  int64_t v;
  if (negative) {
    if (magnitude > kMinMagnitude) return false;
    v = magnitude == kMinMagnitude ? INT64_MIN : -static_cast<int64_t>(magnitude);
  } else {
    if (magnitude > static_cast<uint64_t>(INT64_MAX)) return false;
    v = static_cast<int64_t>(magnitude);
  }
  if (v < min || v > max) return false;
  *out = v;
  return true;
}

bool Json::toUint64(uint64_t max, uint64_t* out) const {
  if (kind != Kind::Int || (negative && magnitude != 0) || magnitude > max) return false;
  *out = magnitude;
  return true;
}

Json Json::makeInt(int64_t v) {
  Json j;
  j.kind = Kind::Int;
  j.negative = v < 0;
  j.magnitude = v < 0 ? static_cast<uint64_t>(-(v + 1)) + 1 : static_cast<uint64_t>(v);
  return j;
}

Json Json::makeUint(uint64_t v) {
  Json j;
  j.kind = Kind::Int;
  j.magnitude = v;
  return j;
}

Json Json::makeString(std::string s) {
  Json j;
  j.kind = Kind::String;
  j.text = std::move(s);
  return j;
}

Json Json::makeBool(bool b) {
  Json j;
  j.kind = Kind::Bool;
  j.boolean = b;
  return j;
}

namespace {

class Parser {
 public:
  Parser(const std::string& s, std::string* error) : s_(s), error_(error) {}

  bool parseDocument(Json* out) {
    skipSpace();
    if (!value(out, 0)) return false;
    skipSpace();
    if (i_ != s_.size()) return fail("end of input");
    return true;
  }

 private:
  bool fail(const char* expected) {
    if (error_ != nullptr) {
      *error_ = std::string("JSON: expected ") + expected + " at byte " + std::to_string(i_) + ", got " +
                (i_ < s_.size() ? "'" + std::string(1, s_[i_]) + "'" : std::string("end of input"));
    }
    return false;
  }

  void skipSpace() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }

  bool literal(const char* word) {
    const std::string w(word);
    if (s_.compare(i_, w.size(), w) != 0) return fail(word);
    i_ += w.size();
    return true;
  }

  bool value(Json* out, int depth) {
    if (depth > 64) return fail("less nesting");
    if (i_ >= s_.size()) return fail("a value");
    const char c = s_[i_];
    if (c == '{') return object(out, depth);
    if (c == '[') return array(out, depth);
    if (c == '"') {
      out->kind = Json::Kind::String;
      return string(&out->text);
    }
    if (c == 't' || c == 'f') {
      out->kind = Json::Kind::Bool;
      out->boolean = c == 't';
      return literal(c == 't' ? "true" : "false");
    }
    if (c == 'n') {
      out->kind = Json::Kind::Null;
      return literal("null");
    }
    return number(out);
  }

  bool object(Json* out, int depth) {
    out->kind = Json::Kind::Object;
    ++i_;
    skipSpace();
    if (i_ < s_.size() && s_[i_] == '}') {
      ++i_;
      return true;
    }
    for (;;) {
      skipSpace();
      std::pair<std::string, Json> m;
      if (i_ >= s_.size() || s_[i_] != '"') return fail("a key string");
      if (!string(&m.first)) return false;
      skipSpace();
      if (i_ >= s_.size() || s_[i_] != ':') return fail("':'");
      ++i_;
      skipSpace();
      if (!value(&m.second, depth + 1)) return false;
      out->members.push_back(std::move(m));
      skipSpace();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return true;
      }
      return fail("',' or '}'");
    }
  }

  bool array(Json* out, int depth) {
    out->kind = Json::Kind::Array;
    ++i_;
    skipSpace();
    if (i_ < s_.size() && s_[i_] == ']') {
      ++i_;
      return true;
    }
    for (;;) {
      skipSpace();
      Json item;
      if (!value(&item, depth + 1)) return false;
      out->items.push_back(std::move(item));
      skipSpace();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return true;
      }
      return fail("',' or ']'");
    }
  }

  static int hexValue(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }

  bool hex4(uint32_t* out) {
    if (i_ + 4 > s_.size()) return fail("4 hex digits");
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      const int h = hexValue(s_[i_ + k]);
      if (h < 0) return fail("4 hex digits");
      v = v * 16 + static_cast<uint32_t>(h);
    }
    i_ += 4;
    *out = v;
    return true;
  }

  static void utf8(uint32_t cp, std::string* out) {
    if (cp < 0x80) {
      out->push_back(static_cast<char>(cp));
    } else if (cp < 0x800) {
      out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
      out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else if (cp < 0x10000) {
      out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
      out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else {
      out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
      out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
      out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    }
  }

  bool string(std::string* out) {
    ++i_;  // opening quote
    for (;;) {
      if (i_ >= s_.size()) return fail("'\"'");
      const char c = s_[i_++];
      if (c == '"') return true;
      if (static_cast<unsigned char>(c) < 0x20) return fail("no control character in a string");
      if (c != '\\') {
        out->push_back(c);
        continue;
      }
      if (i_ >= s_.size()) return fail("an escape");
      const char e = s_[i_++];
      switch (e) {
        case '"': out->push_back('"'); break;
        case '\\': out->push_back('\\'); break;
        case '/': out->push_back('/'); break;
        case 'b': out->push_back('\b'); break;
        case 'f': out->push_back('\f'); break;
        case 'n': out->push_back('\n'); break;
        case 'r': out->push_back('\r'); break;
        case 't': out->push_back('\t'); break;
        case 'u': {
          uint32_t cp = 0;
          if (!hex4(&cp)) return false;
          if (cp >= 0xD800 && cp < 0xDC00 && i_ + 1 < s_.size() && s_[i_] == '\\' && s_[i_ + 1] == 'u') {
            i_ += 2;
            uint32_t lo = 0;
            if (!hex4(&lo)) return false;
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          }
          utf8(cp, out);
          break;
        }
        default: --i_; return fail("a valid escape");
      }
    }
  }

  bool number(Json* out) {
    const size_t start = i_;
    if (i_ < s_.size() && s_[i_] == '-') ++i_;
    const size_t digits = i_;
    while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
    if (i_ == digits) return fail("a value");
    bool integral = true;
    if (i_ < s_.size() && s_[i_] == '.') {
      integral = false;
      ++i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      integral = false;
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
    }
    out->text = s_.substr(start, i_ - start);
    if (integral) {
      uint64_t v = 0;
      const auto r = std::from_chars(s_.data() + digits, s_.data() + i_, v);
      if (r.ec == std::errc() && r.ptr == s_.data() + i_) {
        out->kind = Json::Kind::Int;
        out->negative = s_[start] == '-' && v != 0;  // -0 is 0
        out->magnitude = v;
        return true;
      }
    }
    out->kind = Json::Kind::Number;  // a float or an integer beyond 64 bits: kept as written
    return true;
  }

  const std::string& s_;
  std::string* error_;
  size_t i_ = 0;
};

}  // namespace

bool jsonParse(const std::string& text, Json* out, std::string* error) {
  *out = Json();
  Parser p(text, error);
  return p.parseDocument(out);
}

void appendUint(std::string* out, uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

void appendInt(std::string* out, int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out->append(buf, r.ptr);
}

void appendString(std::string* out, const std::string& s) {
  static const char kHex[] = "0123456789abcdef";
  out->push_back('"');
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out->append("\\\""); break;
      case '\\': out->append("\\\\"); break;
      case '\n': out->append("\\n"); break;
      case '\r': out->append("\\r"); break;
      case '\t': out->append("\\t"); break;
      case '\b': out->append("\\b"); break;
      case '\f': out->append("\\f"); break;
      default:
        if (c < 0x20) {
          out->append("\\u00");
          out->push_back(kHex[c >> 4]);
          out->push_back(kHex[c & 15]);
        } else {
          out->push_back(ch);  // UTF-8 passes through (Python: ensure_ascii=False)
        }
    }
  }
  out->push_back('"');
}

void jsonWriteCanonical(const Json& v, std::string* out) {
  switch (v.kind) {
    case Json::Kind::Null: out->append("null"); break;
    case Json::Kind::Bool: out->append(v.boolean ? "true" : "false"); break;
    case Json::Kind::Int:
      if (v.negative) out->push_back('-');
      appendUint(out, v.magnitude);
      break;
    case Json::Kind::Number: out->append(v.text); break;
    case Json::Kind::String: appendString(out, v.text); break;
    case Json::Kind::Array:
      out->push_back('[');
      for (size_t i = 0; i < v.items.size(); ++i) {
        if (i) out->push_back(',');
        jsonWriteCanonical(v.items[i], out);
      }
      out->push_back(']');
      break;
    case Json::Kind::Object: {
      // Byte order of UTF-8 keys is code-point order.
      std::vector<const std::pair<std::string, Json>*> sorted;
      for (const auto& m : v.members) sorted.push_back(&m);
      std::sort(sorted.begin(), sorted.end(), [](const auto* a, const auto* b) { return a->first < b->first; });
      out->push_back('{');
      for (size_t i = 0; i < sorted.size(); ++i) {
        if (i) out->push_back(',');
        appendString(out, sorted[i]->first);
        out->push_back(':');
        jsonWriteCanonical(sorted[i]->second, out);
      }
      out->push_back('}');
      break;
    }
  }
}

std::string jsonCanonical(const Json& value) {
  std::string out;
  jsonWriteCanonical(value, &out);
  return out;
}

}  // namespace host
}  // namespace frame_spec
}  // namespace moladis
