cmake_minimum_required(VERSION 3.25)
# the fuzz build (CMAKE_C_COMPILER=clang-14, NS_FUZZ) compiles its one C++ file
# with the matching clang++, so that one sanitizer runtime serves both
if(NS_FUZZ AND CMAKE_C_COMPILER MATCHES "clang(-[0-9]+)?$" AND NOT CMAKE_CXX_COMPILER)
  string(REGEX REPLACE "clang(-[0-9]+)?$" "clang++\\1" CMAKE_CXX_COMPILER "${CMAKE_C_COMPILER}")
endif()
project(nanostage VERSION 0.1.0 LANGUAGES C CXX) # C++: lua/services/shortest.cc alone

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
string(REPLACE "-O2" "-O3" CMAKE_C_FLAGS_RELWITHDEBINFO "${CMAKE_C_FLAGS_RELWITHDEBINFO}")
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-Wall -Wextra -Wshadow -Wconversion -Wno-sign-conversion)
# ASan + UBSan for everything (docs/RELIABILITY.md); NS_FUZZ implies it
option(NS_SANITIZE "build with ASan + UBSan" OFF)
if(NS_SANITIZE OR NS_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)

# --- dependencies, as Debian 12 ships them ----------------------------------
find_package(SUNDIALS 6.4 REQUIRED CONFIG)
find_package(Lua 5.4 EXACT REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1>=0.2.5)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(MHD REQUIRED IMPORTED_TARGET libmicrohttpd>=0.9.75) # lua/services/httpd.c: the GUI server
find_package(double-conversion 3 REQUIRED CONFIG)   # lua/services/shortest.cc: CSV numbers
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(KLU_LIBRARY klu REQUIRED)
find_path(UDUNITS2_INCLUDE_DIR udunits2.h REQUIRED)
find_library(UDUNITS2_LIBRARY udunits2 REQUIRED)
find_library(LAPACKE_LIBRARY lapacke REQUIRED)
find_library(M_LIBRARY m REQUIRED)
find_library(GSL_LIBRARY gsl REQUIRED)           # lua/bindings/fit.c: Richards least squares
find_library(GSLCBLAS_LIBRARY gslcblas REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-serial) # lua/services/hdf5.c: sweep results (serial C API)
# lua/services/mpi.c: sweeps on the ranks of an mpirun job (docs/CLUSTER.md); optional
pkg_check_modules(MPI IMPORTED_TARGET ompi-c)
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto) # lua/services/fs.c: SHA-256 of result files

# --- kernel: the numerical core (no Lua, YAML or file I/O) -------------------
file(GLOB NS_KERNEL_SOURCES CONFIGURE_DEPENDS kernel/src/*.c)
add_library(ns_kernel STATIC ${NS_KERNEL_SOURCES})
target_include_directories(ns_kernel PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/kernel/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/nanostage> PRIVATE ${KLU_INCLUDE_DIR})
# the right-hand side is the hot path: no errno from libm lets sqrt inline
target_compile_options(ns_kernel PRIVATE -fno-math-errno)
target_link_libraries(ns_kernel PUBLIC
  SUNDIALS::cvodes_shared SUNDIALS::arkode_shared SUNDIALS::kinsol_shared
  SUNDIALS::sunlinsolklu_shared SUNDIALS::sunlinsoldense_shared
  SUNDIALS::sunmatrixsparse_shared SUNDIALS::sunmatrixdense_shared
  SUNDIALS::nvecserial_shared ${KLU_LIBRARY} ${LAPACKE_LIBRARY} ${M_LIBRARY})
target_compile_definitions(ns_kernel PUBLIC NS_VERSION="${PROJECT_VERSION}")

# --- design: the design-time calculators (the orifice-fed pad's load curve),
# outside the simulation kernel: the model never calls them; the Lua glue
# (core.orifice_curve) and the bearing templates do. Internal: not installed.
add_library(ns_design STATIC lua/services/orifice_design.c)
target_include_directories(ns_design PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lua/services)
target_link_libraries(ns_design PUBLIC ns_kernel) # ns_error
target_compile_options(ns_design PRIVATE -fno-math-errno)

# --- Lua glue: the nanostage.core module and the nanostage host -------------
# lua/core.c assembles nanostage.core from the parts: lua/bindings/ (the
# kernel's objects for Lua) and lua/services/ (YAML, units, files, processes,
# plots, the HTTP server); lua/main.c is the host executable
file(GLOB NS_LUA_SOURCES CONFIGURE_DEPENDS lua/core.c lua/bindings/*.c lua/services/*.c lua/services/*.cc)
list(REMOVE_ITEM NS_LUA_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/lua/services/orifice_design.c
                               ${CMAKE_CURRENT_SOURCE_DIR}/lua/services/mpi.c)
add_library(ns_lua OBJECT ${NS_LUA_SOURCES})
target_include_directories(ns_lua PUBLIC lua lua/services ${LUA_INCLUDE_DIR} ${UDUNITS2_INCLUDE_DIR})
target_link_libraries(ns_lua PUBLIC ns_kernel ns_design PkgConfig::YAML PkgConfig::PLPLOT PkgConfig::MHD double-conversion::double-conversion ${UDUNITS2_LIBRARY})
target_link_libraries(ns_lua PUBLIC ${GSL_LIBRARY} ${GSLCBLAS_LIBRARY} OpenSSL::Crypto PkgConfig::HDF5)

# --- the installation layout (docs/INSTALL.md): one prefix, also the build tree
# PREFIX/bin/nanostage, PREFIX/share/lua/5.4/nanostage/*.lua (the Lua package),
# PREFIX/lib/lua/5.4/nanostage/core.so (for a stock lua5.4), PREFIX/share/nanostage
# (templates, library, examples: the framework's root). The host finds PREFIX
# from its own location; Debian's lua5.4 searches share/lua/5.4 and lib/lua/5.4
# under /usr and /usr/local.
set(NS_LUADIR share/lua/5.4)
set(NS_LUACDIR lib/lua/5.4)
set(NS_DATADIR share/nanostage)
target_compile_definitions(ns_lua PUBLIC NS_LUADIR="${NS_LUADIR}" NS_LUACDIR="${NS_LUACDIR}" NS_DATADIR="${NS_DATADIR}")

# nanostage/core.so, for `require "nanostage"` from a stock lua5.4 (which owns the VM)
add_library(ns_core_module MODULE $<TARGET_OBJECTS:ns_lua>)
target_link_libraries(ns_core_module PRIVATE ns_lua)
set_target_properties(ns_core_module PROPERTIES PREFIX "" OUTPUT_NAME core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${NS_LUACDIR}/nanostage)

# nanostage/mpi.so: the MPI calls of a sweep on an mpirun job, its own module so
# that only a run under mpirun loads libmpi (lua/nanostage/cluster.lua)
if(MPI_FOUND)
  add_library(ns_mpi_module MODULE lua/services/mpi.c)
  target_include_directories(ns_mpi_module PRIVATE ${LUA_INCLUDE_DIR})
  target_link_libraries(ns_mpi_module PRIVATE PkgConfig::MPI)
  set_target_properties(ns_mpi_module PROPERTIES PREFIX "" OUTPUT_NAME mpi
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${NS_LUACDIR}/nanostage)
  install(TARGETS ns_mpi_module LIBRARY DESTINATION ${NS_LUACDIR}/nanostage)
endif()

# the nanostage host: Lua 5.4 embedded, the package preloaded; build/nanostage
# links to build/bin/nanostage, so the build tree is a prefix like an installation
add_executable(nanostage lua/main.c $<TARGET_OBJECTS:ns_lua>)
target_link_libraries(nanostage PRIVATE ns_lua ${LUA_LIBRARIES})
set_target_properties(nanostage PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_custom_command(TARGET nanostage POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E create_symlink bin/nanostage ${CMAKE_BINARY_DIR}/nanostage)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/${NS_LUADIR} ${CMAKE_BINARY_DIR}/${NS_DATADIR})
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/lua/nanostage ${CMAKE_BINARY_DIR}/${NS_LUADIR}/nanostage SYMBOLIC)
foreach(d templates library examples gui-spec lua) # lua: the GUI's static files, lua/gui
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${d} ${CMAKE_BINARY_DIR}/${NS_DATADIR}/${d} SYMBOLIC)
endforeach()

# the man page, generated by the host from the command table of lua/nanostage/cli.lua
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/nanostage.1
  COMMAND $<TARGET_FILE:nanostage> help --man > ${CMAKE_BINARY_DIR}/nanostage.1
  DEPENDS nanostage ${CMAKE_CURRENT_SOURCE_DIR}/lua/nanostage/cli.lua VERBATIM)
add_custom_target(manpage ALL DEPENDS ${CMAKE_BINARY_DIR}/nanostage.1)

# --- install rules and the Debian package (docs/INSTALL.md). The installed tree
# has the layout of the build tree (CMakeLists.txt: NS_LUADIR, NS_LUACDIR,
# NS_DATADIR), relative to CMAKE_INSTALL_PREFIX, so a prefix can be moved.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# the tool: the host, the Lua package, the C module for a stock lua5.4, the
# framework's root (templates, library, examples and the bundled studies)
install(TARGETS nanostage RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ns_core_module LIBRARY DESTINATION ${NS_LUACDIR}/nanostage)
install(DIRECTORY lua/nanostage/ DESTINATION ${NS_LUADIR}/nanostage FILES_MATCHING PATTERN "*.lua")
install(DIRECTORY templates library examples gui-spec DESTINATION ${NS_DATADIR})
install(DIRECTORY lua/gui DESTINATION ${NS_DATADIR}/lua)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${CMAKE_BINARY_DIR}/nanostage.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

# the kernel for C users: find_package(nanostage) gives nanostage::kernel;
# pkg-config --cflags --libs nanostage gives the same
set_target_properties(ns_kernel PROPERTIES EXPORT_NAME kernel)
install(TARGETS ns_kernel EXPORT nanostageTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY kernel/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/nanostage)
set(NS_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/nanostage)
install(EXPORT nanostageTargets NAMESPACE nanostage:: DESTINATION ${NS_CMAKEDIR})
file(WRITE ${CMAKE_BINARY_DIR}/nanostageConfig.cmake
  "include(CMakeFindDependencyMacro)\n"
  "find_dependency(SUNDIALS 6.4 CONFIG)\n"
  "include(\${CMAKE_CURRENT_LIST_DIR}/nanostageTargets.cmake)\n")
write_basic_package_version_file(${CMAKE_BINARY_DIR}/nanostageConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/nanostageConfig.cmake ${CMAKE_BINARY_DIR}/nanostageConfigVersion.cmake
  DESTINATION ${NS_CMAKEDIR})
file(RELATIVE_PATH NS_PC_UP /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
configure_file(kernel/nanostage.pc.in ${CMAKE_BINARY_DIR}/nanostage.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/nanostage.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# cpack -G DEB: the shared-library dependencies from dpkg-shlibdeps, plus the
# modules loaded at run time (lua-cjson, the plplot cairo driver)
set(CPACK_PACKAGE_NAME nanostage)
set(CPACK_PACKAGE_VENDOR nanostage)
set(CPACK_PACKAGE_CONTACT "nanostage maintainers <nanostage@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "dynamic accuracy design of nano-precision positioning stages")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "lua-cjson, plplot-driver-cairo")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "lua5.4, openmpi-bin, python3-h5py") # mpirun (docs/CLUSTER.md), reading results.h5
include(CPack)

# --- tests ------------------------------------------------------------------
enable_testing()
add_subdirectory(tests)

# --- fuzzing: libFuzzer targets (clang-14 + libclang-rt-14-dev), tests/fuzz/ ---
option(NS_FUZZ "libFuzzer targets in tests/fuzz (configure with CMAKE_C_COMPILER=clang-14)" OFF)
if(NS_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "NS_FUZZ needs clang (e.g. -DCMAKE_C_COMPILER=clang-14)")
  endif()
  target_compile_options(ns_kernel PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_options(ns_lua PRIVATE -fsanitize=fuzzer-no-link)
  foreach(t yaml units dump)
    add_executable(fuzz_${t} tests/fuzz/fuzz_target.c $<TARGET_OBJECTS:ns_lua>)
    target_link_libraries(fuzz_${t} PRIVATE ns_lua ${LUA_LIBRARIES})
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(fuzz_${t} PRIVATE NS_SOURCE_ROOT="${CMAKE_CURRENT_SOURCE_DIR}"
      NS_BUILD_PREFIX="${CMAKE_BINARY_DIR}" NS_FUZZ_DRIVER="${t}")
  endforeach()
endif()
