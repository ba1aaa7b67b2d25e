# Benchmarks: built with the project, never run by ctest (speed targets
# belong here, not in timed tests). Run them by hand: see bench/README.md.
# Every bench_*.cpp in this folder is one benchmark program.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE hexflow)
endforeach()
