# Cross build for 64-bit ARM boards (Raspberry Pi 5 and the like) on Debian 12 x86-64.
#   sudo dpkg --add-architecture arm64 && sudo apt-get update
#   sudo apt-get install g++-aarch64-linux-gnu qemu-user libopencv-dev:arm64 libeigen3-dev \
#        libgtest-dev:arm64 libbenchmark-dev:arm64 libcli11-dev libflatbuffers-dev:arm64 \
#        liblz4-dev:arm64 libzstd-dev:arm64 libyaml-cpp-dev:arm64 flatbuffers-compiler
#   cmake -S . -B build/aarch64 -G Ninja -DCMAKE_BUILD_TYPE=Release \
#         -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64-linux-gnu.cmake
#   cmake --build build/aarch64 && ctest --test-dir build/aarch64   # tests run under qemu-aarch64
# Debian's multiarch layout keeps the arm64 libraries and CMake packages in
# /usr/lib/aarch64-linux-gnu, so no separate sysroot is needed. Never time anything under qemu.
# Warning: on Debian 12 libopencv-dev:arm64 cannot sit beside libopencv-dev:amd64 (installing it
# removes the native one); use a separate container or chroot for the cross build, or reinstall
# libopencv-dev afterwards (cmake/bootstrap.sh does when it finds it missing).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
# Host tools (flatc) from the build machine; libraries only from the arm64 side.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64)
