# Kernel unit and validation tests: one executable per tests/kernel/test_*.c.
file(GLOB NS_KERNEL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernel/test_*.c)
foreach(src ${NS_KERNEL_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/kernel)
  target_link_libraries(${name} PRIVATE ns_kernel)
  add_test(NAME kernel/${name} COMMAND ${name})
endforeach()

# Design-time calculators (lua/services/orifice_design.c, the ns_design library): tests/design/test_*.c.
file(GLOB NS_DESIGN_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/design/test_*.c)
foreach(src ${NS_DESIGN_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/kernel) # check.h
  target_link_libraries(${name} PRIVATE ns_design)
  add_test(NAME design/${name} COMMAND ${name})
endforeach()

# Lua tests: each tests/lua/test_*.lua runs in the nanostage host; `require
# "check"` finds tests/lua/check.lua through LUA_PATH (the host never searches
# the working directory).
file(GLOB NS_LUA_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lua/test_*.lua)
foreach(src ${NS_LUA_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME lua/${name} COMMAND nanostage run ${src}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/lua)
  set_tests_properties(lua/${name} PROPERTIES ENVIRONMENT
    "NS_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp;NANOSTAGE_EXE=$<TARGET_FILE:nanostage>;LUA_PATH=${CMAKE_CURRENT_SOURCE_DIR}/lua/?.lua\;\;")
endforeach()

# The golden outputs (tests/golden/golden.sh, docs/RELIABILITY.md): dumps,
# summaries, modes and the quick studies S0, S5 byte for byte as saved. Byte
# identity is a property of one build: a sanitizer build is compiled
# differently (S0's Richards fit took 11 iterations there, 9 here), so that
# build checks memory, not the last digit.
if(NOT NS_SANITIZE)
  add_test(NAME golden/outputs COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden.sh check
           $<TARGET_FILE:nanostage> ${CMAKE_CURRENT_BINARY_DIR}/tmp/golden)
endif()

# Sweeps on an mpirun job and the HDF5 results (tests/cluster/, docs/CLUSTER.md):
# the 3-rank run's files byte for byte the forked run's, resume after a killed
# rank; the HDF5 file read back with Debian's h5py. Skipped (77) without
# mpirun or python3-h5py. The MPI test runs in the sanitizer build too, with
# OpenMPI's own allocations at exit suppressed (tests/fuzz/lsan.supp).
add_test(NAME cluster/mpi COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cluster/test_mpi.sh
         $<TARGET_FILE:nanostage> ${CMAKE_CURRENT_BINARY_DIR}/tmp/cluster_mpi)
add_test(NAME cluster/hdf5 COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cluster/test_hdf5.sh
         $<TARGET_FILE:nanostage> ${CMAKE_CURRENT_BINARY_DIR}/tmp/cluster_hdf5)
set_tests_properties(cluster/mpi cluster/hdf5 PROPERTIES SKIP_RETURN_CODE 77
  ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/lsan.supp")

# The C style (.clang-format, docs/DESIGN_NOTES.md "Habits"): every C and
# C++ file of the repository as clang-format 14 formats it; reformat with
# `clang-format -i FILE`. Skipped (77) where clang-format-14 is not installed.
find_program(CLANG_FORMAT NAMES clang-format-14 clang-format)
add_test(NAME format/check COMMAND sh -c
  "command -v \"$0\" >/dev/null || exit 77; cd \"$1\" && find kernel lua tests -name node_modules -prune -o \\( -name '*.c' -o -name '*.h' -o -name '*.cc' \\) -print0 | xargs -0 \"$0\" --dry-run --Werror"
  ${CLANG_FORMAT} ${CMAKE_SOURCE_DIR})
set_tests_properties(format/check PROPERTIES SKIP_RETURN_CODE 77)

# The package from a stock lua5.4: `require "nanostage"` with the module built here.
find_program(LUA54 lua5.4)
if(LUA54)
  add_test(NAME lua/stock_lua54 COMMAND ${LUA54} -e
    "local ns = require 'nanostage'; local eq = ns.stage('htype_reference'):equilibrium(); assert(eq.residual < 1e-9, eq.residual); print('stock lua5.4: equilibrium residual', eq.residual)")
  set_tests_properties(lua/stock_lua54 PROPERTIES ENVIRONMENT
    "LUA_PATH=${CMAKE_BINARY_DIR}/share/lua/5.4/?.lua\;${CMAKE_BINARY_DIR}/share/lua/5.4/?/init.lua\;\;;LUA_CPATH=${CMAKE_BINARY_DIR}/lib/lua/5.4/?.so\;\;")
endif()

# The installation (docs/INSTALL.md): install into a temporary prefix, move
# it, use it from there; a stock lua5.4 on the build tree through `env`; the
# Debian package installed and run from /usr (as root; a skip otherwise).
add_test(NAME install/relocated COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh
         ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/install)
if(LUA54)
  add_test(NAME install/build_env COMMAND sh -c
    "eval \"$($<TARGET_FILE:nanostage> env)\" && cd / && ${LUA54} -e \"local ns = require 'nanostage'; assert(ns.library.root() == '${CMAKE_BINARY_DIR}/share/nanostage', ns.library.root()); assert(ns.library.index().stage.htype_reference)\"")
endif()
if(NOT (NS_SANITIZE OR NS_FUZZ))
  add_test(NAME install/deb COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install/test_deb.sh
           ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/tmp/deb)
  set_tests_properties(install/deb PROPERTIES SKIP_RETURN_CODE 77)
endif()

# Fuzz corpora as regression tests (NS_FUZZ=ON, clang-14): each target runs
# once over every file of tests/fuzz/corpus/<target>/ (docs/RELIABILITY.md).
if(NS_FUZZ)
  foreach(t yaml units dump)
    add_test(NAME fuzz/${t}_corpus COMMAND $<TARGET_FILE:fuzz_${t}> -runs=0
             ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${t})
    set_tests_properties(fuzz/${t}_corpus PROPERTIES ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/lsan.supp")
  endforeach()
endif()

# Under NS_SANITIZE, the stock lua5.4 (not instrumented) loads the
# instrumented core.so: the ASan runtime must be preloaded.
if((NS_SANITIZE OR NS_FUZZ) AND LUA54)
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE NS_LIBASAN OUTPUT_STRIP_TRAILING_WHITESPACE)
  set_property(TEST lua/stock_lua54 install/build_env lua/test_docs APPEND PROPERTY ENVIRONMENT
    "LD_PRELOAD=${NS_LIBASAN};ASAN_OPTIONS=detect_leaks=0")
  set_property(TEST install/relocated APPEND PROPERTY ENVIRONMENT
    "NS_LUA_PRELOAD=${NS_LIBASAN};NS_SANITIZE_FLAGS=-fsanitize=address,undefined")
endif()

# The GUI (tests/gui/, docs/GUI.md): the API over loopback and the vendored
# files with node's test runner; the workflow in headless Chromium with
# puppeteer-core. The last two need `npm ci --prefix tests/gui` (.ci/run does
# it) and skip without it; the screenshots go to build/tests/gui-screens.
find_program(NODE node)
if(NODE)
  foreach(t api vendor browser)
    # run as a script (not `node --test`, which turns the file's exit status 77 into a failure)
    add_test(NAME gui/${t} COMMAND ${NODE} ${CMAKE_CURRENT_SOURCE_DIR}/gui/${t}.test.js
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/gui)
    set_tests_properties(gui/${t} PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT
      "NANOSTAGE=$<TARGET_FILE:nanostage>;NS_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp;NS_GUI_OUT=${CMAKE_CURRENT_BINARY_DIR}/gui-screens")
  endforeach()
  set_tests_properties(gui/browser PROPERTIES TIMEOUT 900)
else()
  message(STATUS "node not found: the GUI tests are left out")
endif()
