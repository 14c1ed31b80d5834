# Build of the tribodem LIGGGHTS plugin against Debian's LIGGGHTS 3.8 (never rebuilt).
#
#   cmake -S liggghts_plugin -B liggghts_plugin/build && cmake --build liggghts_plugin/build
#
# Produces libliggghts_tribo.so (registers `fix tribocharge`) and the driver
# liggghts-tribo (same command line as `liggghts`).  Nothing is generated outside
# the build directory.
cmake_minimum_required(VERSION 3.18)
project(liggghts_tribo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 11)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(MPI REQUIRED COMPONENTS CXX)

set(LIGGGHTS_INCLUDE_DIR "/usr/include/liggghts" CACHE PATH
    "Directory with the LIGGGHTS 3.8 headers (Debian package libliggghts-dev)")
find_library(LIGGGHTS_LIBRARY NAMES liggghts
             HINTS /usr/lib/x86_64-linux-gnu
             DOC "LIGGGHTS 3.8 shared library (Debian package libliggghts3)")

if(NOT EXISTS "${LIGGGHTS_INCLUDE_DIR}/lammps.h" OR NOT EXISTS "${LIGGGHTS_INCLUDE_DIR}/fix_multisphere.h")
  message(FATAL_ERROR
    "LIGGGHTS headers not found in LIGGGHTS_INCLUDE_DIR='${LIGGGHTS_INCLUDE_DIR}'. "
    "Install them with `apt-get install libliggghts-dev libopenmpi-dev` "
    "or pass -DLIGGGHTS_INCLUDE_DIR=/path/to/liggghts/headers.")
endif()
if(NOT LIGGGHTS_LIBRARY)
  message(FATAL_ERROR
    "libliggghts.so not found. Install it with `apt-get install libliggghts-dev` "
    "or pass -DLIGGGHTS_LIBRARY=/path/to/libliggghts.so.")
endif()

# Compile definitions that must match Debian's build of libliggghts.so.  Do NOT add
# SUPERQUADRIC_ACTIVE_FLAG, NONSPHERICAL_ACTIVE_FLAG or LIGGGHTS_DEBUG: they change
# class layouts (checked at configure time by cmake/abi_check.cpp).
set(TRIBO_LIGGGHTS_DEFS LAMMPS_SMALLBIG OMPI_SKIP_MPICXX)

# ---------------------------------------------------------------------------
# Configure-time ABI check: compile and run a tiny program against the installed
# library; it creates a LAMMPS instance, reaches Modify::fix_map through the same
# explicit-instantiation accessor the plugin uses, and checks the Fix layout by
# reading back a fix it created.  A mismatch stops configuration here instead of
# crashing at run time.
# ---------------------------------------------------------------------------
if(NOT TRIBO_SKIP_ABI_CHECK)
  set(_abi_dir "${CMAKE_BINARY_DIR}/abi_check")
  file(MAKE_DIRECTORY "${_abi_dir}/scratch")
  try_run(TRIBO_ABI_RUN TRIBO_ABI_COMPILE
    "${_abi_dir}" "${CMAKE_CURRENT_SOURCE_DIR}/cmake/abi_check.cpp"
    CMAKE_FLAGS "-DINCLUDE_DIRECTORIES=${LIGGGHTS_INCLUDE_DIR}\;${MPI_CXX_INCLUDE_DIRS}"
    COMPILE_DEFINITIONS -DLAMMPS_SMALLBIG -DOMPI_SKIP_MPICXX -I${CMAKE_CURRENT_SOURCE_DIR}/src
    LINK_LIBRARIES ${LIGGGHTS_LIBRARY} MPI::MPI_CXX
    COMPILE_OUTPUT_VARIABLE _abi_compile_out
    RUN_OUTPUT_VARIABLE _abi_run_out
    ARGS "${_abi_dir}/scratch")
  if(NOT TRIBO_ABI_COMPILE)
    message(FATAL_ERROR "ABI check: cannot compile against LIGGGHTS headers in "
      "'${LIGGGHTS_INCLUDE_DIR}':\n${_abi_compile_out}")
  endif()
  if(NOT TRIBO_ABI_RUN EQUAL 0)
    message(FATAL_ERROR "ABI check: the installed libliggghts.so (${LIGGGHTS_LIBRARY}) does "
      "not match the headers in '${LIGGGHTS_INCLUDE_DIR}' (exit ${TRIBO_ABI_RUN}):\n"
      "${_abi_run_out}\nUse Debian 12's liggghts 3.8.0 packages, or set -DTRIBO_SKIP_ABI_CHECK=ON "
      "at your own risk.")
  endif()
  string(REGEX MATCH "TRIBO_ABI_OK[^\n]*" _abi_summary "${_abi_run_out}")
  string(REPLACE "TRIBO_ABI_OK " "" _abi_summary "${_abi_summary}")
  message(STATUS "LIGGGHTS ABI check passed: ${_abi_summary}")
endif()

option(TRIBO_WERROR "Treat warnings in tribodem's own code as errors (make lint)" OFF)
set(TRIBO_WARN -Wall -Wextra)
if(TRIBO_WERROR)
  list(APPEND TRIBO_WARN -Werror)
endif()

add_library(liggghts_tribo SHARED
  src/fix_tribocharge.cpp
  src/tribo_register.cpp)
target_include_directories(liggghts_tribo PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src")
# LIGGGHTS headers are third-party: include them as system headers so that
# -Wall -Wextra reports only our own code.
target_include_directories(liggghts_tribo SYSTEM PUBLIC "${LIGGGHTS_INCLUDE_DIR}")
target_compile_definitions(liggghts_tribo PUBLIC ${TRIBO_LIGGGHTS_DEFS})
target_compile_options(liggghts_tribo PRIVATE ${TRIBO_WARN})
# let the compiler inline the fix's own helpers (a -fPIC library otherwise calls each
# through the PLT, since it could be interposed); results are unchanged (issue 16 item 6)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-fno-semantic-interposition TRIBO_HAS_NO_INTERPOSITION)
if(TRIBO_HAS_NO_INTERPOSITION)
  target_compile_options(liggghts_tribo PRIVATE -fno-semantic-interposition)
endif()
target_link_libraries(liggghts_tribo PUBLIC ${LIGGGHTS_LIBRARY} MPI::MPI_CXX)

add_executable(liggghts-tribo src/tribo_driver.cpp)
target_compile_options(liggghts-tribo PRIVATE ${TRIBO_WARN})
target_link_libraries(liggghts-tribo PRIVATE liggghts_tribo)
set_target_properties(liggghts-tribo PROPERTIES
  BUILD_RPATH "$ORIGIN"
  INSTALL_RPATH "$ORIGIN/../lib")

# Kernel unit test: no LIGGGHTS needed.
enable_testing()
add_executable(test_tribocharge_kernel tests/test_tribocharge_kernel.cpp)
target_include_directories(test_tribocharge_kernel PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_compile_options(test_tribocharge_kernel PRIVATE ${TRIBO_WARN})
add_test(NAME tribocharge_kernel COMMAND test_tribocharge_kernel)
add_executable(test_fresh_area_kernel tests/test_fresh_area_kernel.cpp)
target_include_directories(test_fresh_area_kernel PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_compile_options(test_fresh_area_kernel PRIVATE ${TRIBO_WARN})
add_test(NAME fresh_area_kernel COMMAND test_fresh_area_kernel)
# C entry points of the fresh-area kernel for the Python cross-check (ctypes)
add_library(tribo_fresh_area_capi SHARED tests/fresh_area_capi.cpp)
target_include_directories(tribo_fresh_area_capi PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_compile_options(tribo_fresh_area_capi PRIVATE ${TRIBO_WARN})
# C entry points of the charge law and of the contact state machine for the Python
# cross-checks (tests/plugin/test_tribocharge_kernel_parity.py, test_contact_trace.py)
add_library(tribo_kernel_capi SHARED tests/tribocharge_capi.cpp)
target_include_directories(tribo_kernel_capi PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_compile_options(tribo_kernel_capi PRIVATE ${TRIBO_WARN})
add_library(tribo_contact_state_capi SHARED tests/contact_state_capi.cpp)
target_include_directories(tribo_contact_state_capi PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_compile_options(tribo_contact_state_capi PRIVATE ${TRIBO_WARN})

include(GNUInstallDirs)
install(TARGETS liggghts_tribo LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS liggghts-tribo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
