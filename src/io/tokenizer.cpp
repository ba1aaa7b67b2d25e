#include <hexflow/IO/internal/Tokenizer.h>

#include <charconv>
#include <cmath>
#include <cstring>

namespace hexflow {
namespace internal {

bool parse_int(std::string_view s, std::int64_t& value) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') {
    ++b;
    if (b == e || *b == '-') return false;
  }
  auto r = std::from_chars(b, e, value);
  return r.ec == std::errc() && r.ptr == e;
}

bool parse_real(std::string_view s, double& value) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') {
    ++b;
    if (b == e || *b == '-') return false;
  }
  auto r = std::from_chars(b, e, value, std::chars_format::general);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(value);
}

namespace {
char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }
} // namespace

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}

bool istarts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

std::string quoted(std::string_view token) {
  constexpr std::size_t max_shown = 40;
  std::string s = "'";
  const std::size_t n = token.size() < max_shown ? token.size() : max_shown;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c < 32 || c >= 127) {
      static const char hex[] = "0123456789abcdef";
      s += "\\x";
      s += hex[c >> 4];
      s += hex[c & 15];
    } else {
      s += static_cast<char>(c);
    }
  }
  if (n < token.size()) s += "...";
  s += "'";
  return s;
}

std::string_view trim(std::string_view s) {
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

Tokenizer::Tokenizer(std::string file, std::string_view text, char comment)
    : file_(std::move(file)),
      begin_(text.data()),
      pos_(text.data()),
      end_(text.data() + text.size()),
      comment_(comment) {
  long newlines = 0;
  for (const char* p = begin_;
       (p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end_ - p)))) != nullptr;
       ++p)
    ++newlines;
  eof_line_ = newlines + ((text.empty() || text.back() == '\n') ? 0 : 1);
  if (eof_line_ == 0) eof_line_ = 1;
}

std::string_view Tokenizer::rest_of_line() {
  token_line_ = line_;
  const char* b = pos_;
  while (pos_ != end_ && *pos_ != '\n') ++pos_;
  const char* e = pos_;
  if (pos_ != end_) {
    ++pos_;
    ++line_;
  }
  if (e != b && e[-1] == '\r') --e;
  return std::string_view(b, static_cast<std::size_t>(e - b));
}

bool Tokenizer::next_line_starts_with(std::string_view keyword) const {
  const char* p = pos_;
  while (p != end_ && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  if (p == end_ || *p != '\n') return false;
  ++p;
  if (static_cast<std::size_t>(end_ - p) < keyword.size()) return false;
  return iequals(std::string_view(p, keyword.size()), keyword);
}

const char* Tokenizer::take_binary(std::size_t nbytes) {
  token_line_ = line_;
  const char* b = pos_;
  pos_ += nbytes;
  // Keep counting physical lines, so that later messages match an editor's.
  for (const char* p = b;
       (p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(pos_ - p)))) != nullptr;
       ++p)
    ++line_;
  return b;
}

void Tokenizer::fail(const std::string& message) const { throw Input_error(file_, token_line_, message); }

void Tokenizer::fail_not_keyword(std::string_view found, const char* expected) const {
  double number;
  if (parse_real(found, number))
    fail("found the number " + quoted(found) + " where " + expected +
         " was expected (more values than the last count announced?)");
  fail("expected " + std::string(expected) + ", found " + quoted(found));
}

void Tokenizer::fail_at(long line, const std::string& message) const {
  throw Input_error(file_, line, message);
}

} // namespace internal
} // namespace hexflow
