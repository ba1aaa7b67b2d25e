#ifndef HEXFLOW_INTERNAL_JSON_WRITER_H
#define HEXFLOW_INTERNAL_JSON_WRITER_H

/// \file internal/json_writer.h
/// A small dependency-free JSON builder for reports: objects, arrays,
/// numbers, booleans, null and strings, written in order into a string.
///
/// \code
///   internal::Json_writer w;          // indent 2; 0 writes one line
///   w.begin_object();
///   w.member("hexes", 12);
///   w.key("min").value(-0.5);
///   w.key("materials").begin_array().value(1).value(2).end_array();
///   w.end_object();
///   std::string text = w.str();
/// \endcode
///
/// Floating-point numbers are written with 17 significant digits (they read
/// back to the same double), independent of the C locale. JSON has no
/// infinity or NaN: they are written as the strings "inf", "-inf" and "nan".
/// Strings are escaped (quote, backslash, control characters); other bytes,
/// UTF-8 included, are copied. Misuse (a value in an object without a key, a
/// key outside an object, unbalanced ends) is a programmer error, checked
/// with assert.

#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace hexflow {
namespace internal {

class Json_writer {
public:
  /// `indent` spaces per nesting level, one member or element per line; 0
  /// writes everything on one line with no spaces.
  explicit Json_writer(int indent = 2) : indent_(indent < 0 ? 0 : indent) {}

  Json_writer& begin_object() { return open('{', true); }
  Json_writer& end_object() { return close('}', true); }
  Json_writer& begin_array() { return open('[', false); }
  Json_writer& end_array() { return close(']', false); }

  /// The key of the next value in the current object.
  Json_writer& key(std::string_view k) {
    assert(!stack_.empty() && stack_.back().is_object && !pending_key_);
    separate();
    write_string(k);
    out_ += indent_ > 0 ? ": " : ":";
    pending_key_ = true;
    return *this;
  }

  Json_writer& value(std::string_view s) {
    before_value();
    write_string(s);
    return *this;
  }
  Json_writer& value(const char* s) { return value(std::string_view(s)); }
  Json_writer& value(const std::string& s) { return value(std::string_view(s)); }
  Json_writer& value(bool b) {
    before_value();
    out_ += b ? "true" : "false";
    return *this;
  }
  Json_writer& null() {
    before_value();
    out_ += "null";
    return *this;
  }
  /// Integers (any integral type but bool) are written exactly.
  template <class T, std::enable_if_t<std::is_integral<T>::value && !std::is_same<T, bool>::value, int> = 0>
  Json_writer& value(T v) {
    before_value();
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out_.append(buf, r.ptr);
    return *this;
  }
  Json_writer& value(double v) {
    if (std::isnan(v)) return value(std::string_view("nan"));
    if (std::isinf(v)) return value(std::string_view(v > 0 ? "inf" : "-inf"));
    before_value();
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
    out_.append(buf, r.ptr);
    return *this;
  }
  Json_writer& value(float v) { return value(static_cast<double>(v)); }

  /// key(k).value(v)
  template <class T>
  Json_writer& member(std::string_view k, const T& v) {
    return key(k).value(v);
  }
  /// An array of values, e.g. a std::vector<int>.
  template <class Range>
  Json_writer& array(const Range& values) {
    begin_array();
    for (const auto& v : values) value(v);
    return end_array();
  }

  /// True when every object and array opened has been closed.
  bool complete() const { return stack_.empty() && !out_.empty(); }
  /// The text written so far (a complete JSON document once `complete()`).
  const std::string& str() const { return out_; }

private:
  struct Level {
    bool is_object;
    std::size_t count;  // members or elements written
  };

  Json_writer& open(char c, bool is_object) {
    before_value();
    out_ += c;
    stack_.push_back({is_object, 0});
    return *this;
  }
  Json_writer& close(char c, bool is_object) {
    assert(!stack_.empty() && stack_.back().is_object == is_object && !pending_key_);
    (void)is_object;
    const bool empty = stack_.back().count == 0;
    stack_.pop_back();
    if (!empty) newline();
    out_ += c;
    return *this;
  }
  // Comma and line break before a member or an element.
  void separate() {
    Level& top = stack_.back();
    if (top.count++ > 0) out_ += ',';
    newline();
  }
  void before_value() {
    if (pending_key_) {  // the value of a member: already separated by key()
      pending_key_ = false;
      return;
    }
    assert(stack_.empty() ? out_.empty() : !stack_.back().is_object);  // one top-level value; keys in objects
    if (!stack_.empty()) separate();
  }
  void newline() {
    if (indent_ == 0) return;
    out_ += '\n';
    out_.append(stack_.size() * static_cast<std::size_t>(indent_), ' ');
  }
  void write_string(std::string_view s) {
    out_ += '"';
    for (char ch : s) {
      const auto c = static_cast<unsigned char>(ch);
      switch (ch) {
        case '"': out_ += "\\\""; break;
        case '\\': out_ += "\\\\"; break;
        case '\b': out_ += "\\b"; break;
        case '\f': out_ += "\\f"; break;
        case '\n': out_ += "\\n"; break;
        case '\r': out_ += "\\r"; break;
        case '\t': out_ += "\\t"; break;
        default:
          if (c < 0x20) {
            static const char hex[] = "0123456789abcdef";
            out_ += "\\u00";
            out_ += hex[c >> 4];
            out_ += hex[c & 15];
          } else {
            out_ += ch;
          }
      }
    }
    out_ += '"';
  }

  int indent_;
  std::string out_;
  std::vector<Level> stack_;
  bool pending_key_ = false;
};

} // namespace internal
} // namespace hexflow

#endif
