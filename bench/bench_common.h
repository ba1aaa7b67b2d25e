// Timing and peak memory for the benchmarks.
#ifndef HEXFLOW_BENCH_COMMON_H
#define HEXFLOW_BENCH_COMMON_H

#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <string>

namespace hexflow_bench {

/// Resident set size and its peak, in MiB, from /proc/self/status (Linux).
inline void memory_mib(double& rss, double& peak) {
  std::ifstream in("/proc/self/status");
  rss = peak = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) rss = std::stod(line.substr(6)) / 1024.0;
    if (line.rfind("VmHWM:", 0) == 0) peak = std::stod(line.substr(6)) / 1024.0;
  }
}

/// Prints one stage per line: name, seconds, RSS after, peak RSS so far.
class Stage_timer {
public:
  // Wall seconds and CPU seconds of this process: on a shared machine the
  // CPU time is the steadier figure.
  Stage_timer() {
    std::printf("%-34s %10s %10s %12s %12s\n", "stage", "wall s", "CPU s", "RSS MiB", "peak MiB");
  }
  void start() {
    t0_ = std::chrono::steady_clock::now();
    c0_ = std::clock();
  }
  double stop(const char* name) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double c = static_cast<double>(std::clock() - c0_) / CLOCKS_PER_SEC;
    double rss, peak;
    memory_mib(rss, peak);
    std::printf("%-34s %10.3f %10.3f %12.1f %12.1f\n", name, s, c, rss, peak);
    std::fflush(stdout);
    total_ += s;
    return s;
  }
  double total() const { return total_; }

private:
  std::chrono::steady_clock::time_point t0_;
  std::clock_t c0_ = 0;
  double total_ = 0;
};

} // namespace hexflow_bench

#endif
