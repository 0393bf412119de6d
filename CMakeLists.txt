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
option(IMD_FUZZ "Build the libFuzzer harnesses (clang; implies the sanitizers)" OFF)

# The data folder (calib/ and drops/, whole) is installed as DATADIR/imudrop; a tool finds it
# from its own folder, IMD_DATA_REL away (../share/imudrop), so that an installed tool needs
# no source tree. The build tree mirrors that: build/share/imudrop links to the source tree.
include(GNUInstallDirs)
file(RELATIVE_PATH IMD_DATA_REL "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/imudrop")
set(IMD_DATA_DIRS calib drops)
cmake_path(ABSOLUTE_PATH IMD_DATA_REL BASE_DIRECTORY "${CMAKE_BINARY_DIR}/tools" NORMALIZE
           OUTPUT_VARIABLE IMD_BUILD_DATA)
cmake_path(IS_PREFIX CMAKE_BINARY_DIR "${IMD_BUILD_DATA}" NORMALIZE IMD_BUILD_DATA_INSIDE)
if(NOT IMD_BUILD_DATA_INSIDE)
  message(FATAL_ERROR "the data folder ${IMD_DATA_REL} from the tools' folder would lie outside "
                      "the build tree: keep CMAKE_INSTALL_BINDIR and CMAKE_INSTALL_DATADIR "
                      "under one prefix")
endif()
file(MAKE_DIRECTORY "${IMD_BUILD_DATA}")
foreach(d IN LISTS IMD_DATA_DIRS)
  file(CREATE_LINK "${PROJECT_SOURCE_DIR}/${d}" "${IMD_BUILD_DATA}/${d}" SYMBOLIC)
  install(DIRECTORY ${d} DESTINATION ${CMAKE_INSTALL_DATADIR}/imudrop)
endforeach()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wstrict-prototypes)
if(IMD_WERROR)
  add_compile_options(-Werror)
endif()
if(IMD_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IMD_FUZZ needs clang: cmake -DCMAKE_C_COMPILER=clang-14 -DIMD_FUZZ=ON")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  set(IMD_SANITIZE ON)
endif()
if(IMD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
# The tools linked fully static, the C library too: no loader at start-up, a third fewer page
# faults and a quarter less CPU for a drop's run of each (docs/performance.md). The sanitizers
# need the shared C library, and valgrind's memcheck cannot follow malloc in a static program:
# its gate builds the tools with this OFF (.ci/run, docs/quality.md).
option(IMD_STATIC_EXE "Link the tools fully static, the C library too (faster start-up)" ON)
if(IMD_SANITIZE)
  set(IMD_STATIC_EXE OFF)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)
# Debian ships no pkg-config file for libcsv
find_path(CSV_INCLUDE_DIR csv.h REQUIRED)
find_library(CSV_LIBRARY csv REQUIRED)
# Each tool is a process, and a chain of four starts four: loading GSL and FFTW as shared
# objects (their relocations, the pages they touch) is 1-2 ms of each start on a virtual
# machine, where a page fault costs 12-20 us, a third of a drop's run of decode
# (docs/performance.md). Debian's -dev packages ship the archives too; OFF links the shared
# objects (a security update of GSL or FFTW then needs no rebuild).
option(IMD_STATIC_LIBS "Link libcsv, inih, GSL and FFTW from their static archives (faster start-up)" ON)
if(IMD_STATIC_LIBS)
  set(IMD_DEP_LIBS)
  foreach(lib csv inih gsl gslcblas fftw3)
    find_library(IMD_LIB_${lib} NAMES lib${lib}.a REQUIRED)
    list(APPEND IMD_DEP_LIBS ${IMD_LIB_${lib}})
  endforeach()
else()
  set(IMD_DEP_LIBS ${CSV_LIBRARY} PkgConfig::INIH PkgConfig::GSL PkgConfig::FFTW3)
endif()

add_subdirectory(lib)
add_subdirectory(tools)
add_subdirectory(bench)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
