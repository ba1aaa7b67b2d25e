#ifndef HEXFLOW_IO_INTERNAL_OUTPUT_H
#define HEXFLOW_IO_INTERNAL_OUTPUT_H

/// \file IO/internal/Output.h
/// The one output path of every writer: a buffered file writer with exact
/// number formatting (shortest round-trip text for reals, big-endian binary)
/// and the atomic file replacement (temporary file in the same folder, then
/// rename).

#include <hexflow/IO/read_hex_mesh.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace hexflow {
namespace internal {

class Output {
public:
  explicit Output(std::FILE* file) : file_(file), buffer_(capacity) {}
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;

  void put(char c) {
    reserve(1);
    buffer_[used_++] = c;
  }
  void text(std::string_view s);
  /// Decimal integer.
  void integer(std::int64_t v);
  /// Shortest text that reads back as exactly `v` (std::to_chars).
  void real(double v);
  /// `v` as big-endian bytes (VTK BINARY).
  template <class T>
  void big_endian(T v) {
    static_assert(sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4 || sizeof(T) == 8, "");
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    reserve(sizeof(T));
    if (is_little_endian())
      for (std::size_t i = 0; i < sizeof(T); ++i) buffer_[used_++] = static_cast<char>(b[sizeof(T) - 1 - i]);
    else
      for (std::size_t i = 0; i < sizeof(T); ++i) buffer_[used_++] = static_cast<char>(b[i]);
  }

  /// Writes out what is buffered; false when the file reported an error.
  bool flush();

private:
  static constexpr std::size_t capacity = std::size_t(1) << 20;
  static bool is_little_endian() {
    const std::uint16_t one = 1;
    unsigned char b;
    std::memcpy(&b, &one, 1);
    return b == 1;
  }
  void reserve(std::size_t n) {
    if (used_ + n > capacity) flush();
  }

  std::FILE* file_;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  bool failed_ = false;
};

/// Writes `filename` through `produce`, atomically: into
/// `<filename>.tmp.<pid>.<n>` in the same folder, then renamed over
/// `filename`. On any failure (cannot create, write error, full disk,
/// exception from `produce`) the temporary is removed, an existing
/// `filename` is left untouched and io_error is returned.
IO_report write_atomically(const std::string& filename, const std::function<void(Output&)>& produce);

} // namespace internal
} // namespace hexflow

#endif
