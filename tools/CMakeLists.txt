# Every tool: tools/<name>.c over lib/, one man page generated from its option table.
set(IMD_TOOLS decode encode calib fftspec kin kinfit synth sim peaks compare)
set(IMD_TOOLS ${IMD_TOOLS} PARENT_SCOPE) # the tests and the install rules take every one

add_library(imd_tool STATIC imd_tool.c)
target_link_libraries(imd_tool PUBLIC imudrop)
target_include_directories(imd_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

foreach(tool IN LISTS IMD_TOOLS)
  add_executable(${tool} ${tool}.c)
  target_link_libraries(${tool} PRIVATE imd_tool)
  target_compile_definitions(${tool} PRIVATE IMD_CALIB_DIR="${IMD_CALIB_DIR}")
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/man/${tool}.1
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man
    COMMAND ${tool} --man > ${CMAKE_BINARY_DIR}/man/${tool}.1
    DEPENDS ${tool} VERBATIM)
  list(APPEND IMD_MAN_PAGES ${CMAKE_BINARY_DIR}/man/${tool}.1)
  install(TARGETS ${tool} RUNTIME DESTINATION bin)
  install(FILES ${CMAKE_BINARY_DIR}/man/${tool}.1 DESTINATION share/man/man1)
endforeach()
add_custom_target(man ALL DEPENDS ${IMD_MAN_PAGES})
