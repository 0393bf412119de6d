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
