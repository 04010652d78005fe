# Benchmarks: one file each, bench_<what>.cpp, Google Benchmark. Figures in docs/performance.md.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${_benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE benchmark::benchmark calstand_calibration calstand_noise
    calstand_protocol calstand_formats calstand_config calstand_planning)
endforeach()
