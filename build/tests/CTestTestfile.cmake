# CMake generated Testfile for 
# Source directory: /work/main/tests
# Build directory: /work/main/build/tests
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
add_test([=[kernel/test_displacement]=] "/work/main/build/tests/test_displacement")
set_tests_properties([=[kernel/test_displacement]=] PROPERTIES  _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;8;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[kernel/test_dynamics]=] "/work/main/build/tests/test_dynamics")
set_tests_properties([=[kernel/test_dynamics]=] PROPERTIES  _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;8;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[kernel/test_interferometer]=] "/work/main/build/tests/test_interferometer")
set_tests_properties([=[kernel/test_interferometer]=] PROPERTIES  _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;8;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[kernel/test_metrics]=] "/work/main/build/tests/test_metrics")
set_tests_properties([=[kernel/test_metrics]=] PROPERTIES  _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;8;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[kernel/test_trajectory]=] "/work/main/build/tests/test_trajectory")
set_tests_properties([=[kernel/test_trajectory]=] PROPERTIES  _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;8;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[lua/test_fs]=] "/work/main/build/nanostage" "run" "/work/main/tests/lua/test_fs.lua")
set_tests_properties([=[lua/test_fs]=] PROPERTIES  ENVIRONMENT "NS_TEST_TMP=/work/main/build/tests/tmp" WORKING_DIRECTORY "/work/main/tests/lua" _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;15;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[lua/test_htype]=] "/work/main/build/nanostage" "run" "/work/main/tests/lua/test_htype.lua")
set_tests_properties([=[lua/test_htype]=] PROPERTIES  ENVIRONMENT "NS_TEST_TMP=/work/main/build/tests/tmp" WORKING_DIRECTORY "/work/main/tests/lua" _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;15;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[lua/test_integrators]=] "/work/main/build/nanostage" "run" "/work/main/tests/lua/test_integrators.lua")
set_tests_properties([=[lua/test_integrators]=] PROPERTIES  ENVIRONMENT "NS_TEST_TMP=/work/main/build/tests/tmp" WORKING_DIRECTORY "/work/main/tests/lua" _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;15;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[lua/test_library]=] "/work/main/build/nanostage" "run" "/work/main/tests/lua/test_library.lua")
set_tests_properties([=[lua/test_library]=] PROPERTIES  ENVIRONMENT "NS_TEST_TMP=/work/main/build/tests/tmp" WORKING_DIRECTORY "/work/main/tests/lua" _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;15;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[lua/test_schema]=] "/work/main/build/nanostage" "run" "/work/main/tests/lua/test_schema.lua")
set_tests_properties([=[lua/test_schema]=] PROPERTIES  ENVIRONMENT "NS_TEST_TMP=/work/main/build/tests/tmp" WORKING_DIRECTORY "/work/main/tests/lua" _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;15;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[lua/test_units]=] "/work/main/build/nanostage" "run" "/work/main/tests/lua/test_units.lua")
set_tests_properties([=[lua/test_units]=] PROPERTIES  ENVIRONMENT "NS_TEST_TMP=/work/main/build/tests/tmp" WORKING_DIRECTORY "/work/main/tests/lua" _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;15;add_test;/work/main/tests/CMakeLists.txt;0;")
add_test([=[lua/test_yaml]=] "/work/main/build/nanostage" "run" "/work/main/tests/lua/test_yaml.lua")
set_tests_properties([=[lua/test_yaml]=] PROPERTIES  ENVIRONMENT "NS_TEST_TMP=/work/main/build/tests/tmp" WORKING_DIRECTORY "/work/main/tests/lua" _BACKTRACE_TRIPLES "/work/main/tests/CMakeLists.txt;15;add_test;/work/main/tests/CMakeLists.txt;0;")
