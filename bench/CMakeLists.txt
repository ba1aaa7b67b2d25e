# Benchmarks: built with the project, never run by ctest (speed targets
# belong here, not in timed tests). Run them by hand: see bench/README.md.
add_executable(bench_foundation bench_foundation.cpp)
target_link_libraries(bench_foundation PRIVATE hexflow)
