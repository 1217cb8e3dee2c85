# Cross build for a 64-bit Arm board (aarch64) with Debian's cross compiler against Debian's arm64
# multiarch packages (installed side by side with the amd64 ones: deploy/build-aarch64.sh).
# Tests run under qemu-aarch64-static (user-mode emulation), so `ctest` works in the build tree.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# Debian multiarch: arm64 libraries and CMake package files in /usr/lib/aarch64-linux-gnu.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /usr)
# Programs (protoc, fastddsgen) are the build machine's; libraries and packages the target's.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
find_program(MAPLESS_QEMU_AARCH64 qemu-aarch64-static)
if(MAPLESS_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${MAPLESS_QEMU_AARCH64})
endif()
# pkg-config (used by the packages' own CMake files, e.g. for OpenSSL) reads the arm64 .pc files.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")
