# Benchmarks: programs that measure and print one table (docs/performance.md):
#   cmake --build build --target bench
# Each program also runs alone and prints the table's header first.
foreach(b decode calib fftspec kin pipeline sim hostile)
  add_executable(bench_${b} bench_${b}.c)
  target_link_libraries(bench_${b} PRIVATE imudrop)
endforeach()

# The long check of imd_num (hundreds of millions of values against libc):
#   cmake --build build --target check-num
add_executable(check_num check_num.c)
target_link_libraries(check_num PRIVATE imudrop)
add_custom_target(check-num COMMAND check_num USES_TERMINAL
  COMMENT "imd_num against snprintf and strtod on 300 million values (minutes)")

set(quiet ${CMAKE_COMMAND} -E env BENCH_NO_HEADER=1)
add_custom_target(bench
  COMMAND bench_decode $<TARGET_FILE:decode> ${CMAKE_BINARY_DIR}
  COMMAND ${quiet} $<TARGET_FILE:bench_calib> $<TARGET_FILE:calib> ${PROJECT_SOURCE_DIR}/calib ${CMAKE_BINARY_DIR}
  COMMAND ${quiet} $<TARGET_FILE:bench_fftspec> $<TARGET_FILE:fftspec> ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}
  COMMAND ${quiet} $<TARGET_FILE:bench_kin> $<TARGET_FILE:kin> ${PROJECT_SOURCE_DIR}/drops/demo/demo.ini ${CMAKE_BINARY_DIR} $<TARGET_FILE:kinfit>
  COMMAND ${quiet} $<TARGET_FILE:bench_pipeline> $<TARGET_FILE_DIR:decode> ${PROJECT_SOURCE_DIR}/drops/demo/demo.lst ${PROJECT_SOURCE_DIR}/calib ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/numpy_chain.py
  COMMAND ${quiet} $<TARGET_FILE:bench_sim> $<TARGET_FILE:sim> ${PROJECT_SOURCE_DIR}/drops/models/baseline.ini
  COMMAND check_num 3000000
  COMMAND ${quiet} $<TARGET_FILE:bench_hostile> $<TARGET_FILE_DIR:decode> ${CMAKE_BINARY_DIR}
  DEPENDS bench_decode bench_calib bench_fftspec bench_kin bench_pipeline bench_sim bench_hostile check_num decode calib fftspec kin kinfit sim
  USES_TERMINAL
  COMMENT "Benchmarks (docs/performance.md)")

# kinfit's coverage check (docs/kinfit.md): twenty synthetic drops with known biases, noise and
# hysteresis through the whole chain; prints each case and the share inside the 95 % intervals.
add_custom_target(kinfit-coverage
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/kinfit-coverage
  COMMAND ${CMAKE_COMMAND} -E env PATH=$<TARGET_FILE_DIR:decode>:$ENV{PATH}
    IMD_WORK=${CMAKE_BINARY_DIR}/kinfit-coverage sh tests/cli/kinfit_checks.sh coverage 1 20
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  DEPENDS decode calib fftspec kinfit synth
  USES_TERMINAL
  COMMENT "kinfit's coverage check (docs/kinfit.md)")
