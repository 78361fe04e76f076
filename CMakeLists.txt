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

# Installed layout: the program in bin/, its shipped data in share/ballplate/ (found there by
# config::findDataFile), a desktop entry and icon where desktops look for them.
include(GNUInstallDirs)
set(BALLPLATE_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/ballplate)
install(TARGETS ballplate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES calib/rig.json calib/plate_board.json calib/twin_camera.yml calib/c270.yml
  calib/README.md DESTINATION ${BALLPLATE_DATA_INSTALL_DIR}/calib)
install(FILES assets/plate_sticker.png assets/plate_sticker.svg assets/wiring.svg
  assets/ballplate.svg DESTINATION ${BALLPLATE_DATA_INSTALL_DIR}/assets)
if(AVR_GCC)
  install(FILES ${PROJECT_BINARY_DIR}/firmware/ballplate_firmware.hex
    DESTINATION ${BALLPLATE_DATA_INSTALL_DIR}/firmware)
endif()
install(FILES firmware/README.md firmware/PROTOCOL.md
  DESTINATION ${BALLPLATE_DATA_INSTALL_DIR}/firmware)
install(FILES assets/ballplate.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES assets/ballplate.svg
  DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})

# `cpack -G DEB` in the build folder: a Debian package whose dependencies dpkg-shlibdeps reads
# from the program's libraries; avrdude (for flashing) is recommended, not required.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ballplate)
set(CPACK_PACKAGE_VENDOR "ballplate developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "Ball-on-plate controller for a camera-watched 3RRS rig, with a digital twin")
set(CPACK_PACKAGE_CONTACT "ballplate developers <ballplate@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The window icon is an SVG: Qt reads it through a plugin no library check can see.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libqt5svg5")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "avrdude")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
include(CPack)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
