# Cross-build for the board's companion computer (aarch64, Debian 12) against the arm64 sysroot
# that tools/arm64-sysroot makes; tests run under qemu-user (ctest uses the emulator below).
#
#   tools/arm64-sysroot && cmake --preset arm64 && cmake --build --preset arm64 && ctest --preset arm64
#
# Sysroot: -DGICI_ARM64_SYSROOT=DIR, else $GICI_ARM64_SYSROOT, else
# ${GICI_CACHE_DIR:-$HOME/.cache/gici-fw}/sysroot-arm64 (the folder tools/arm64-sysroot fills).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

if(NOT GICI_ARM64_SYSROOT)
  if(DEFINED ENV{GICI_ARM64_SYSROOT} AND NOT "$ENV{GICI_ARM64_SYSROOT}" STREQUAL "")
    set(GICI_ARM64_SYSROOT "$ENV{GICI_ARM64_SYSROOT}")
  elseif(DEFINED ENV{GICI_CACHE_DIR} AND NOT "$ENV{GICI_CACHE_DIR}" STREQUAL "")
    set(GICI_ARM64_SYSROOT "$ENV{GICI_CACHE_DIR}/sysroot-arm64")
  else()
    set(GICI_ARM64_SYSROOT "$ENV{HOME}/.cache/gici-fw/sysroot-arm64")
  endif()
endif()
if(NOT EXISTS "${GICI_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/libc.so.6")
  message(FATAL_ERROR "aarch64 toolchain: no arm64 sysroot at ${GICI_ARM64_SYSROOT}; "
                      "run tools/arm64-sysroot first")
endif()
set(GICI_ARM64_SYSROOT "${GICI_ARM64_SYSROOT}" CACHE PATH "arm64 Debian 12 sysroot")
# try_compile projects re-read this file: hand them the same sysroot.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES GICI_ARM64_SYSROOT)

set(CMAKE_SYSROOT "${GICI_ARM64_SYSROOT}")
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc-12)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++-12)

# Headers, libraries and CMake package files from the sysroot only; programs (pkg-config,
# protoc, ...) from the build machine.
set(CMAKE_FIND_ROOT_PATH "${GICI_ARM64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (libserialport): the target's .pc files, paths prefixed with the sysroot.
set(ENV{PKG_CONFIG_DIR} "")
set(ENV{PKG_CONFIG_LIBDIR}
    "${GICI_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${GICI_ARM64_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${GICI_ARM64_SYSROOT}")

# Test binaries run under qemu-user with the sysroot as the target's root (its loader and
# shared libraries); no binfmt_misc registration needed.
find_program(GICI_QEMU_AARCH64 NAMES qemu-aarch64-static qemu-aarch64)
if(GICI_QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR "${GICI_QEMU_AARCH64};-L;${GICI_ARM64_SYSROOT}")
endif()
