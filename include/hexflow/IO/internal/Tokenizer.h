#ifndef HEXFLOW_IO_INTERNAL_TOKENIZER_H
#define HEXFLOW_IO_INTERNAL_TOKENIZER_H

/// \file IO/internal/Tokenizer.h
/// The one tokenizer of every text reader: whitespace-separated tokens over a
/// buffer read whole, with 1-based line numbers, optional `#` comments, raw
/// line access (titles, quoted names) and binary blocks (VTK BINARY), and the
/// number parsing shared by all readers (std::from_chars, locale-free).
/// Every failure throws `Input_error(file, line, message)`.

#include <hexflow/Hex_mesh_data.h>
#include <hexflow/Status.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>

namespace hexflow {
namespace internal {

/// Parses a whole token as a decimal integer (optional sign). False on any
/// other text or on overflow.
bool parse_int(std::string_view s, std::int64_t& value);

/// Parses a whole token as a finite real (optional sign, decimal or
/// scientific notation). False on any other text, inf or nan.
bool parse_real(std::string_view s, double& value);

/// ASCII case-insensitive comparisons.
bool iequals(std::string_view a, std::string_view b);
bool istarts_with(std::string_view s, std::string_view prefix);

/// `'token'` for messages, shortened when long, control bytes escaped.
std::string quoted(std::string_view token);

/// `s` without leading and trailing blanks (spaces, tabs, '\r').
std::string_view trim(std::string_view s);

/// A message part given either as text or as a callable returning text (so
/// that the hot paths build no string unless something fails).
template <class D>
std::string describe(const D& d) {
  if constexpr (std::is_invocable_v<const D&>)
    return std::string(d());
  else
    return std::string(d);
}

class Tokenizer {
public:
  /// `text` must outlive the tokenizer. `comment`: a character that starts a
  /// comment running to the end of the line, or '\0' for none.
  Tokenizer(std::string file, std::string_view text, char comment = '\0');

  const std::string& file() const { return file_; }
  /// Line of the last token read (or of the last raw line / binary block).
  long line() const { return token_line_; }
  /// Number of the last line of the file (where "unexpected end of file" is reported).
  long last_line() const { return eof_line_; }
  /// Bytes not consumed yet.
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - pos_); }

  /// Skips blanks and comments; true when nothing follows.
  bool at_end() {
    skip_blanks();
    return pos_ == end_;
  }

  /// The next token without consuming it (empty at the end of the file).
  std::string_view peek() {
    skip_blanks();
    const char* p = pos_;
    while (p != end_ && !is_blank(*p)) ++p;
    return std::string_view(pos_, static_cast<std::size_t>(p - pos_));
  }

  /// The next token if it is on the current line (empty otherwise); consumes nothing.
  std::string_view peek_on_line() const {
    const char* p = pos_;
    while (p != end_ && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    const char* b = p;
    while (p != end_ && !is_blank(*p)) ++p;
    return std::string_view(b, static_cast<std::size_t>(p - b));
  }

  /// The next token, or an empty view at the end of the file.
  std::string_view next_token() {
    skip_blanks();
    token_line_ = line_;
    const char* b = pos_;
    while (pos_ != end_ && !is_blank(*pos_)) ++pos_;
    last_token_ = std::string_view(b, static_cast<std::size_t>(pos_ - b));
    return last_token_;
  }

  /// The last token read.
  std::string_view last_token() const { return last_token_; }

  /// The next token; "unexpected end of file (expected WHAT)" at the end.
  template <class D>
  std::string_view next(const D& what) {
    std::string_view t = next_token();
    if (t.empty()) fail_eof(what);
    return t;
  }

  /// The next token as an integer; "expected WHAT, found 'x'" otherwise.
  template <class D>
  std::int64_t next_int(const D& what) {
    std::string_view t = next(what);
    std::int64_t v;
    if (!parse_int(t, v)) fail_expected(t, what);
    return v;
  }

  /// The next token as an integer that fits in an int.
  template <class D>
  int next_int32(const D& what) {
    std::int64_t v = next_int(what);
    if (v < INT32_MIN || v > INT32_MAX)
      fail(describe(what) + " " + std::to_string(v) + " does not fit in a 32-bit int");
    return static_cast<int>(v);
  }

  /// The next token as a finite real.
  template <class D>
  double next_real(const D& what) {
    std::string_view t = next(what);
    double v;
    if (!parse_real(t, v)) fail_expected(t, what);
    return v;
  }

  /// The next token as a count of items that each take at least
  /// `min_bytes_per_item` bytes of what is left of the file: a negative count,
  /// or one the file is too small to hold, fails here, before anything is
  /// allocated for it.
  template <class D>
  std::int64_t next_count(const D& what, std::size_t min_bytes_per_item) {
    std::int64_t n = next_int(what);
    check_count(n, what, min_bytes_per_item);
    return n;
  }

  /// Fails unless `n` items of `min_bytes_per_item` bytes can follow.
  template <class D>
  void check_count(std::int64_t n, const D& what, std::size_t min_bytes_per_item) const {
    if (n < 0) fail(describe(what) + " is negative (" + std::to_string(n) + ")");
    if (min_bytes_per_item > 0 && static_cast<std::uint64_t>(n) > remaining() / min_bytes_per_item)
      fail(describe(what) + " " + std::to_string(n) + " is more than the rest of the file can hold (" +
           std::to_string(remaining()) + " bytes): a wrong count or a truncated file");
  }

  /// Consumes the next token, which must be `keyword` (case-insensitive).
  void expect(std::string_view keyword) {
    std::string_view t = next(keyword);
    if (!iequals(t, keyword)) fail_expected(t, keyword);
  }

  /// Consumes and returns what is left of the current line (no newline, no
  /// trailing '\r'); moves to the start of the next line.
  std::string_view rest_of_line();

  /// Skips to the start of the next line.
  void skip_rest_of_line() { rest_of_line(); }

  /// Consumes the rest of the current line, then `n` non-blank,
  /// non-comment lines (records of a line-based section).
  template <class D>
  void skip_lines(std::int64_t n, const D& what) {
    rest_of_line();
    for (std::int64_t i = 0; i < n; ++i) {
      if (at_end()) fail_eof(what);
      token_line_ = line_;
      rest_of_line();
    }
  }

  /// Binary-safe look-ahead: whether, after the blanks ending the current
  /// line, the next line starts with `keyword` (case-insensitive). Consumes
  /// nothing.
  bool next_line_starts_with(std::string_view keyword) const;

  /// Binary data: the rest of the current line must be blank; the `nbytes`
  /// bytes after its newline are returned and consumed.
  template <class D>
  const char* binary_block(std::size_t nbytes, const D& what) {
    finish_header_line(what);
    if (nbytes > remaining())
      fail("truncated binary data: " + describe(what) + " needs " + std::to_string(nbytes) + " bytes, only " +
           std::to_string(remaining()) + " follow");
    return take_binary(nbytes);
  }

  /// Throws `Input_error(file, line(), message)`.
  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void fail_at(long line, const std::string& message) const;

  template <class D>
  [[noreturn]] void fail_expected(std::string_view found, const D& what) const {
    fail("expected " + describe(what) + ", found " + quoted(found));
  }
  /// `found` where a keyword (`expected`, e.g. "a VTK keyword") should be: a
  /// number there means the last count was too small, which the message says.
  [[noreturn]] void fail_not_keyword(std::string_view found, const char* expected) const;

  template <class D>
  [[noreturn]] void fail_eof(const D& what) const {
    fail_at(eof_line_, "unexpected end of file (expected " + describe(what) + ")");
  }

private:
  static bool is_blank(char c) {
    return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
  }
  void skip_blanks() {
    while (pos_ != end_) {
      const char c = *pos_;
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f') {
        ++pos_;
      } else if (c == comment_ && comment_ != '\0') {
        while (pos_ != end_ && *pos_ != '\n') ++pos_;
      } else {
        return;
      }
    }
  }
  template <class D>
  void finish_header_line(const D& what) {
    while (pos_ != end_ && (*pos_ == ' ' || *pos_ == '\t' || *pos_ == '\r')) ++pos_;
    if (pos_ == end_) fail_eof(describe(what));
    if (*pos_ != '\n') {
      token_line_ = line_;
      fail_expected(peek(), "end of line before " + describe(what));
    }
    ++pos_;
    ++line_;
  }
  const char* take_binary(std::size_t nbytes);

  std::string file_;
  const char* begin_;
  const char* pos_;
  const char* end_;
  char comment_;
  long line_ = 1;
  long token_line_ = 1;
  long eof_line_ = 1;
  std::string_view last_token_;
};

} // namespace internal
} // namespace hexflow

#endif
