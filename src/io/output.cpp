#include <hexflow/IO/internal/Output.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <exception>
#include <new>

#ifdef _WIN32
#include <process.h>
#define HEXFLOW_GETPID _getpid
#else
#include <unistd.h>
#define HEXFLOW_GETPID getpid
#endif

namespace hexflow {
namespace internal {

void Output::text(std::string_view s) {
  while (!s.empty()) {
    if (used_ == capacity) flush();
    const std::size_t n = std::min(s.size(), capacity - used_);
    std::memcpy(buffer_.data() + used_, s.data(), n);
    used_ += n;
    s.remove_prefix(n);
  }
}

void Output::integer(std::int64_t v) {
  reserve(24);
  auto r = std::to_chars(buffer_.data() + used_, buffer_.data() + capacity, v);
  used_ = static_cast<std::size_t>(r.ptr - buffer_.data());
}

void Output::real(double v) {
  reserve(32);
  auto r = std::to_chars(buffer_.data() + used_, buffer_.data() + capacity, v);
  used_ = static_cast<std::size_t>(r.ptr - buffer_.data());
}

bool Output::flush() {
  if (used_ > 0 && !failed_) {
    if (std::fwrite(buffer_.data(), 1, used_, file_) != used_) failed_ = true;
  }
  used_ = 0;
  return !failed_;
}

namespace {

std::string error_text(int err) { return err != 0 ? std::string(": ") + std::strerror(err) : std::string(); }

IO_report io_failure(const std::string& filename, const std::string& what) {
  IO_report r;
  r.status = Status::io_error;
  r.file = filename;
  r.message = filename + ": " + what;
  return r;
}

} // namespace

IO_report write_atomically(const std::string& filename, const std::function<void(Output&)>& produce) {
  static std::atomic<unsigned long> counter{0};
  const std::string temporary =
      filename + ".tmp." + std::to_string(HEXFLOW_GETPID()) + "." + std::to_string(counter.fetch_add(1));
  errno = 0;
  std::FILE* f = std::fopen(temporary.c_str(), "wb");
  if (f == nullptr) return io_failure(filename, "cannot create " + temporary + error_text(errno));

  std::string failure;
  try {
    Output out(f);
    produce(out);
    errno = 0;
    if (!out.flush() || std::fflush(f) != 0 || std::ferror(f)) failure = "write error" + error_text(errno);
  } catch (const std::bad_alloc&) {
    failure = "out of memory while writing";
  } catch (const std::exception& e) {
    failure = e.what();
  }
  errno = 0;
  if (std::fclose(f) != 0 && failure.empty()) failure = "write error on close" + error_text(errno);
  if (failure.empty()) {
    errno = 0;
    if (std::rename(temporary.c_str(), filename.c_str()) != 0)
      failure = "cannot rename " + temporary + " to " + filename + error_text(errno);
  }
  if (!failure.empty()) {
    std::remove(temporary.c_str());
    return io_failure(filename, failure);
  }
  IO_report r;
  r.file = filename;
  return r;
}

} // namespace internal
} // namespace hexflow
