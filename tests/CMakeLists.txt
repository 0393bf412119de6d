# Unit tests: one program per lib module, known answers, tests/imd_test.h.
foreach(t frames tape stream layout listing)
  add_executable(test_${t} test_${t}.c)
  target_link_libraries(test_${t} PRIVATE imudrop)
  target_compile_definitions(test_${t} PRIVATE IMD_CALIB_DIR="${IMD_CALIB_DIR}")
  add_test(NAME unit_${t} COMMAND test_${t})
endforeach()
