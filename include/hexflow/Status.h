#ifndef HEXFLOW_STATUS_H
#define HEXFLOW_STATUS_H

/// \file Status.h
/// The status every hexflow operation returns in its report, and the error
/// type used to carry a located input problem (file, line, element).

#include <stdexcept>
#include <string>

namespace hexflow {

/// Outcome of an operation. Every report carries one.
enum class Status {
  success,             ///< done as asked
  target_not_reached,  ///< done, but a quality target was missed; the best result is kept
  solver_failed,       ///< a numerical solver failed; positions were restored
  invalid_input,       ///< the input was refused; nothing was changed
  io_error             ///< a file could not be opened, read or written
};

inline const char* to_string(Status s) {
  switch (s) {
    case Status::success: return "success";
    case Status::target_not_reached: return "target_not_reached";
    case Status::solver_failed: return "solver_failed";
    case Status::invalid_input: return "invalid_input";
    case Status::io_error: return "io_error";
  }
  return "unknown";
}

/// A problem with the input, located as precisely as it can be: the file and
/// line for file formats, the element (hex or vertex index) for mesh data.
/// `what()` is a complete message: "FILE:LINE: message" or
/// "hex 17: message". Thrown inside the library only; every public entry
/// catches it and returns it in its report.
class Input_error : public std::runtime_error {
public:
  Input_error(const std::string& file, long line, const std::string& message)
      : std::runtime_error(format(file, line, message)), file_(file), line_(line) {}
  explicit Input_error(const std::string& message) : std::runtime_error(message) {}

  const std::string& file() const { return file_; }
  long line() const { return line_; }   ///< 1-based, 0 when not known

private:
  static std::string format(const std::string& file, long line, const std::string& m) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    return s.empty() ? m : s + ": " + m;
  }
  std::string file_;
  long line_ = 0;
};

} // namespace hexflow

#endif
