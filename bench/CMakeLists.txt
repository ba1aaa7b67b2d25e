# Benchmarks: built with the project, never run by ctest (speed targets
# belong here, not in timed tests). Run them by hand: see bench/README.md.
add_executable(bench_foundation bench_foundation.cpp)
target_link_libraries(bench_foundation PRIVATE hexflow)
add_executable(bench_optimize bench_optimize.cpp)
target_link_libraries(bench_optimize PRIVATE hexflow)
add_executable(bench_pillow bench_pillow.cpp)
target_link_libraries(bench_pillow PRIVATE hexflow)
add_executable(bench_fairing bench_fairing.cpp)
target_link_libraries(bench_fairing PRIVATE hexflow)
add_executable(bench_segmentation bench_segmentation.cpp)
target_link_libraries(bench_segmentation PRIVATE hexflow)
