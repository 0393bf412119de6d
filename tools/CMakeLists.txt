# Every tool: tools/<name>.c over lib/, one man page generated from its option table.
set(IMD_TOOLS decode encode calib fftspec kin kinfit synth sim peaks compare)
set(IMD_TOOLS ${IMD_TOOLS} PARENT_SCOPE) # the tests and the install rules take every one

add_library(imd_tool STATIC imd_tool.c)
target_link_libraries(imd_tool PUBLIC imudrop)
target_include_directories(imd_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# one version, project(VERSION); the data folder from the tools' folder (top-level CMakeLists)
target_compile_definitions(imd_tool PUBLIC IMD_VERSION="${PROJECT_VERSION}"
  IMD_DATA_REL="${IMD_DATA_REL}")

foreach(tool IN LISTS IMD_TOOLS)
  add_executable(${tool} ${tool}.c)
  target_link_libraries(${tool} PRIVATE imd_tool)
  if(IMD_STATIC_EXE)
    target_link_options(${tool} PRIVATE -static)
  endif()
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/man/${tool}.1
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man
    COMMAND ${tool} --man > ${CMAKE_BINARY_DIR}/man/${tool}.1
    DEPENDS ${tool} VERBATIM)
  list(APPEND IMD_MAN_PAGES ${CMAKE_BINARY_DIR}/man/${tool}.1)
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES ${CMAKE_BINARY_DIR}/man/${tool}.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endforeach()
add_custom_target(man ALL DEPENDS ${IMD_MAN_PAGES})
