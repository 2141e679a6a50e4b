# A project outside the lbmpc tree that uses the installed package, as a user's would:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<lbmpc install prefix> && cmake --build build
cmake_minimum_required(VERSION 3.25)
project(lbmpc_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(lbmpc 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lbmpc::lbmpc)

# The embeddable core alone, built as firmware would be.
add_executable(core_consumer core_main.cpp)
target_link_libraries(core_consumer PRIVATE lbmpc::core)
target_compile_options(core_consumer PRIVATE -fno-exceptions -fno-rtti)
