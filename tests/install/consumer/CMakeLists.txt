# A C user of the installed kernel library: find_package(nanostage) (and the
# same through pkg-config), from tests/install/test_install.sh.
cmake_minimum_required(VERSION 3.25)
project(consumer LANGUAGES C)
find_package(nanostage 0.1 REQUIRED CONFIG)
add_executable(myprog main.c)
target_link_libraries(myprog PRIVATE nanostage::kernel)
