# Kernel unit and validation tests: one executable per tests/kernel/test_*.c.
file(GLOB NS_KERNEL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernel/test_*.c)
foreach(src ${NS_KERNEL_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/kernel)
  target_link_libraries(${name} PRIVATE ns_kernel)
  add_test(NAME kernel/${name} COMMAND ${name})
endforeach()

# Lua tests: each tests/lua/test_*.lua runs in the nanostage host.
file(GLOB NS_LUA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lua/test_*.lua)
foreach(src ${NS_LUA_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME lua/${name} COMMAND nanostage run ${src}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/lua)
  set_tests_properties(lua/${name} PROPERTIES ENVIRONMENT
    "NS_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp;NANOSTAGE_EXE=$<TARGET_FILE:nanostage>")
endforeach()

# The package from a stock lua5.4: `require "nanostage"` with the module built here.
find_program(LUA54 lua5.4)
if(LUA54)
  add_test(NAME lua/stock_lua54 COMMAND ${LUA54} -e
    "local ns = require 'nanostage'; local eq = ns.stage('htype_reference'):equilibrium(); assert(eq.residual < 1e-9, eq.residual); print('stock lua5.4: equilibrium residual', eq.residual)")
  set_tests_properties(lua/stock_lua54 PROPERTIES ENVIRONMENT
    "LUA_PATH=${CMAKE_SOURCE_DIR}/lua/?.lua\;${CMAKE_SOURCE_DIR}/lua/?/init.lua\;\;;LUA_CPATH=${CMAKE_BINARY_DIR}/lib/?.so\;\;")
endif()
