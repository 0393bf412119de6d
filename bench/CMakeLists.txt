# Benchmarks: programs that measure and print (docs/performance.md).
# Not part of the test suite: run them with `cmake --build build --target bench`.
add_executable(bench_decode bench_decode.c)
target_link_libraries(bench_decode PRIVATE imudrop)

add_custom_target(bench
  COMMAND bench_decode $<TARGET_FILE:decode> ${CMAKE_BINARY_DIR}
  DEPENDS bench_decode decode
  USES_TERMINAL
  COMMENT "Benchmarks (docs/performance.md)")

add_executable(bench_calib bench_calib.c)
target_link_libraries(bench_calib PRIVATE imudrop)
add_custom_target(bench_calib_run
  COMMAND bench_calib $<TARGET_FILE:calib> ${IMD_CALIB_DIR} ${CMAKE_BINARY_DIR}
  DEPENDS bench_calib calib USES_TERMINAL)
add_dependencies(bench bench_calib_run)

add_executable(bench_fftspec bench_fftspec.c)
target_link_libraries(bench_fftspec PRIVATE m)
add_custom_target(bench_fftspec_run
  COMMAND bench_fftspec $<TARGET_FILE:fftspec> ${CMAKE_CURRENT_SOURCE_DIR}/scipy_periodogram.py ${CMAKE_BINARY_DIR}
  DEPENDS bench_fftspec fftspec USES_TERMINAL)
add_dependencies(bench bench_fftspec_run)
