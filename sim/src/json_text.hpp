#pragma once
// Private to sim/: JSON text written into one reused buffer (the MCAP recording's messages,
// run_recording.cpp), so that a message allocates nothing once the buffer has grown to its
// size. Commas are placed by the writer; numbers are the shortest text that reads back as the
// same double (std::to_chars), so the text depends only on the values.
//
//     JsonText j;
//     j.open('{').key("x").num(1.5).key("names").open('[').str("a").str("b").close(']').close('}');
//     // j.text() == R"({"x":1.5,"names":["a","b"]})"
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace trackgrasp::sim::detail {

class JsonText {
 public:
  void clear() {
    s_.clear();
    first_.clear();
  }
  const std::string& text() const { return s_; }
  /// '{' or '[' as a value (after key(), in an array, or at the top).
  JsonText& open(char bracket) {
    value_separator();
    s_ += bracket;
    first_.push_back(true);
    return *this;
  }
  JsonText& close(char bracket) {
    s_ += bracket;
    first_.pop_back();
    return *this;
  }
  /// An object's key; the value follows.
  JsonText& key(std::string_view k) {
    if (!first_.empty() && !first_.back()) s_ += ',';
    if (!first_.empty()) first_.back() = false;
    quoted(k);
    s_ += ':';
    after_key_ = true;
    return *this;
  }
  /// A finite double; a non-finite one is written as null (JSON has no NaN).
  JsonText& num(double v) {
    value_separator();
    if (!std::isfinite(v)) {
      s_ += "null";
      return *this;
    }
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v == 0.0 ? 0.0 : v);
    s_.append(buf, r.ptr);
    return *this;
  }
  JsonText& integer(std::int64_t v) {
    value_separator();
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s_.append(buf, r.ptr);
    return *this;
  }
  JsonText& boolean(bool v) {
    value_separator();
    s_ += v ? "true" : "false";
    return *this;
  }
  JsonText& str(std::string_view v) {
    value_separator();
    quoted(v);
    return *this;
  }
  /// Characters appended as they are, as one value (a base64 string's body: the caller writes
  /// the quotes with raw_begin_string / raw_end_string).
  std::string& raw_begin_string() {
    value_separator();
    s_ += '"';
    return s_;
  }
  void raw_end_string() { s_ += '"'; }

 private:
  void value_separator() {
    if (after_key_) {
      after_key_ = false;
      return;
    }
    if (!first_.empty() && !first_.back()) s_ += ',';
    if (!first_.empty()) first_.back() = false;
  }
  void quoted(std::string_view v) {
    s_ += '"';
    for (const char c : v) {
      if (c == '"' || c == '\\') {
        s_ += '\\';
        s_ += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        static constexpr char kHex[] = "0123456789abcdef";
        s_ += "\\u00";
        s_ += kHex[(c >> 4) & 0xF];
        s_ += kHex[c & 0xF];
      } else {
        s_ += c;
      }
    }
    s_ += '"';
  }
  std::string s_;
  std::vector<bool> first_;  // per open bracket: nothing written in it yet
  bool after_key_ = false;
};

}  // namespace trackgrasp::sim::detail
