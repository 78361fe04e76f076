cmake_minimum_required(VERSION 3.22)
project(ballplate VERSION 0.1.0 LANGUAGES C CXX)

option(BALLPLATE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

set(CMAKE_C_STANDARD 99)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)

add_subdirectory(src)

# The Arduino firmware, built with Debian's avr-gcc through its own Makefile.
find_program(AVR_GCC avr-gcc)
if(AVR_GCC)
  set(BALLPLATE_FIRMWARE_ELF ${PROJECT_BINARY_DIR}/firmware/ballplate_firmware.elf)
  add_custom_target(firmware ALL
    COMMAND make --no-print-directory -C ${PROJECT_SOURCE_DIR}/firmware BUILD=${PROJECT_BINARY_DIR}/firmware
    BYPRODUCTS ${BALLPLATE_FIRMWARE_ELF}
    COMMENT "Building the Arduino firmware"
    USES_TERMINAL)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
