# Install rules and the Debian package (docs/INSTALL.md). The installed tree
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
configure_file(cmake/nanostage.pc.in ${CMAKE_BINARY_DIR}/nanostage.pc @ONLY)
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
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "lua5.4")
include(CPack)
