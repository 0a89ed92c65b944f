# Cross-compiling for 64-bit ARM Linux (vehicle computers) with Debian's
# cross compiler (crossbuild-essential-arm64) against an arm64 Debian root
# that holds the target's libraries and headers (`./auvmap cross arm64`
# builds one with debootstrap).
#
#   cmake -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
#         -DAUVMAP_SYSROOT=/path/to/arm64/root ...
#
# Programs run at build time (fastddsgen) are the host's; target programs
# (test discovery, CTest) run under qemu-user with the root as their
# library prefix.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(AUVMAP_SYSROOT "$ENV{AUVMAP_SYSROOT}" CACHE PATH "The arm64 Debian root to build against")
# try_compile projects read this file again: hand them the root.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES AUVMAP_SYSROOT)
if(NOT AUVMAP_SYSROOT OR NOT EXISTS "${AUVMAP_SYSROOT}/usr/lib/aarch64-linux-gnu")
  message(FATAL_ERROR "AUVMAP_SYSROOT = '${AUVMAP_SYSROOT}': must be an arm64 Debian root "
                      "(it needs usr/lib/aarch64-linux-gnu)")
endif()
set(CMAKE_SYSROOT "${AUVMAP_SYSROOT}")

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Libraries, headers and CMake packages from the root only; programs from
# the host.
set(CMAKE_FIND_ROOT_PATH "${AUVMAP_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (cpp-httplib) reads the root's .pc files and prefixes their
# paths with the root.
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${AUVMAP_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR} "${AUVMAP_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${AUVMAP_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

find_program(AUVMAP_QEMU_AARCH64 qemu-aarch64)
if(AUVMAP_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${AUVMAP_QEMU_AARCH64};-L;${AUVMAP_SYSROOT}")
endif()
