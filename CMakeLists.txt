cmake_minimum_required(VERSION 3.25)
project(imudrop VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON) # getline, ssize_t (POSIX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(IMD_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(IMD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(IMD_CALIB_DIR "${CMAKE_CURRENT_SOURCE_DIR}/calib" CACHE PATH
    "Where the tools find calibration and layout files by default")

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes)
if(IMD_WERROR)
  add_compile_options(-Werror)
endif()
if(IMD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
# Debian ships no pkg-config file for libcsv
find_path(CSV_INCLUDE_DIR csv.h REQUIRED)
find_library(CSV_LIBRARY csv REQUIRED)

add_subdirectory(lib)
add_subdirectory(tools)
add_subdirectory(bench)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
