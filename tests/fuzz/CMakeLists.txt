# Fuzz harnesses (docs/quality.md).  The corpus is always replayed through each
# harness as a regression test; with -DIMD_FUZZ=ON and clang the harnesses are
# also built as libFuzzer programs (fuzz_NAME), for the CI smoke run and longer runs.
set(IMD_FUZZ_HARNESSES tape stream config curve)

foreach(h IN LISTS IMD_FUZZ_HARNESSES)
  add_executable(replay_${h} replay.c fuzz_${h}.c)
  target_link_libraries(replay_${h} PRIVATE imudrop)
  file(GLOB corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h}/*)
  add_test(NAME fuzz_replay_${h} COMMAND replay_${h} ${corpus})
  if(IMD_FUZZ)
    add_executable(fuzz_${h} fuzz_${h}.c)
    target_link_libraries(fuzz_${h} PRIVATE imudrop)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
