# Runtime tests: tables come from synthetic truths (synthetic_table.*) through
# the real writer, so they run without the builder.
add_library(ctab_runtime_testlib STATIC synthetic_table.cc)
# Eigen (headers only): every_query_path.h holds three-valued tables to the
# exact model of common/model, which libctab compiles in.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_link_libraries(ctab_runtime_testlib PUBLIC ctab_common ctab_format ctab_runtime
  Eigen3::Eigen)
target_include_directories(ctab_runtime_testlib PUBLIC ${PROJECT_SOURCE_DIR})

ctab_add_test(ctab_runtime_query_test
  SOURCES query_test.cc
  LIBS ctab_runtime_testlib)

ctab_add_test(ctab_runtime_corruption_test
  SOURCES corruption_test.cc
  LIBS ctab_runtime_testlib)

ctab_add_test(ctab_runtime_golden_test
  SOURCES golden_test.cc
  LIBS ctab_runtime_testlib)

# The C API from C99 (not C++): compiles ctab.h as C and links libctab.so.
add_executable(ctab_runtime_c_api_test c_api_test.c)
set_target_properties(ctab_runtime_c_api_test PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF
  LINKER_LANGUAGE C)
target_compile_options(ctab_runtime_c_api_test PRIVATE -pedantic-errors)
target_compile_definitions(ctab_runtime_c_api_test PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(ctab_runtime_c_api_test PRIVATE ${PROJECT_SOURCE_DIR}/runtime/include)
target_link_libraries(ctab_runtime_c_api_test PRIVATE ctab_runtime_shared m)
add_test(NAME ctab_runtime_c_api_test COMMAND ctab_runtime_c_api_test)

# libctab.so must not depend on the builder's libraries (nor libctab.a on
# libxxhash).
add_test(NAME ctab_runtime_link_check
  COMMAND ${CMAKE_COMMAND} -DLIB=$<TARGET_FILE:ctab_runtime_shared>
          -DSTATIC=$<TARGET_FILE:ctab_runtime>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/link_check.cmake)

ctab_add_test(ctab_runtime_motion_test
  SOURCES motion_test.cc
  LIBS ctab_runtime_testlib)

ctab_add_test(ctab_runtime_motion_coarse_test
  SOURCES motion_coarse_test.cc
  LIBS ctab_runtime_testlib)

find_package(Threads REQUIRED)
ctab_add_test(ctab_runtime_thread_test
  SOURCES thread_test.cc
  LIBS ctab_runtime_testlib Threads::Threads)

# Fuzz target: with clang, a real libFuzzer binary (not run by ctest); in
# every build, a driver that runs the target over golden + mutated files.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(ctab_fuzz_table_open fuzz_table_open.cc)
  target_compile_options(ctab_fuzz_table_open PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(ctab_fuzz_table_open PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(ctab_fuzz_table_open PRIVATE ctab_runtime)
endif()
add_executable(ctab_runtime_fuzz_driver fuzz_driver.cc fuzz_table_open.cc)
target_link_libraries(ctab_runtime_fuzz_driver PRIVATE ctab_runtime_testlib)
target_compile_definitions(ctab_runtime_fuzz_driver PRIVATE CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME ctab_runtime_fuzz_driver COMMAND ctab_runtime_fuzz_driver 5000)

# The resealing fuzz target (every_query_path.h): the same pair of a
# libFuzzer binary (clang) and a driver in every build.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(ctab_fuzz_table_reseal fuzz_table_reseal.cc)
  target_compile_options(ctab_fuzz_table_reseal PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(ctab_fuzz_table_reseal PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(ctab_fuzz_table_reseal PRIVATE ctab_runtime Eigen3::Eigen)
endif()
add_executable(ctab_runtime_fuzz_reseal_driver fuzz_driver.cc fuzz_table_reseal.cc)
target_link_libraries(ctab_runtime_fuzz_reseal_driver PRIVATE ctab_runtime_testlib)
target_compile_definitions(ctab_runtime_fuzz_reseal_driver PRIVATE
  CTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME ctab_runtime_fuzz_reseal_driver COMMAND ctab_runtime_fuzz_reseal_driver 1500)

# Semantic mutations, resealed, then every query path (reseal_fuzz_test.cc
# says how to run it under ASan + UBSan).
ctab_add_test(ctab_runtime_reseal_fuzz_test
  SOURCES reseal_fuzz_test.cc
  LIBS ctab_runtime_testlib)

ctab_add_test(ctab_runtime_cpp_wrapper_test
  SOURCES cpp_wrapper_test.cc
  LIBS ctab_runtime_testlib)

ctab_add_test(ctab_runtime_tool_test
  SOURCES ctab_tool_test.cc
  LIBS ctab_common)
add_dependencies(ctab_runtime_tool_test ctab)

# The command lines of ctab (query, info, serve with DDS, help) and ctab-sim
# (when built) as processes; ctab-build keygen for info --trust.
ctab_add_test(ctab_runtime_command_line_test
  SOURCES command_line_test.cc)
if(TARGET ctab_dds)
  set(CTAB_TEST_HAVE_SERVE 1)
else()
  set(CTAB_TEST_HAVE_SERVE 0)
endif()
target_compile_definitions(ctab_runtime_command_line_test PRIVATE
  CTAB_VERSION_STRING="${CTAB_VERSION_STRING}" CTAB_TEST_HAVE_SERVE=${CTAB_TEST_HAVE_SERVE})
add_dependencies(ctab_runtime_command_line_test ctab ctab-build)
if(TARGET ctab-sim)
  add_dependencies(ctab_runtime_command_line_test ctab-sim)
endif()

ctab_add_test(ctab_runtime_pair_lookup_test
  SOURCES pair_lookup_test.cc
  LIBS ctab_runtime_testlib)

ctab_add_test(ctab_runtime_directory_test
  SOURCES directory_test.cc
  LIBS ctab_runtime_testlib)

ctab_add_test(ctab_runtime_bitmap_test
  SOURCES bitmap_test.cc
  LIBS ctab_runtime_testlib)

ctab_add_test(ctab_runtime_slice_store_test
  SOURCES slice_store_test.cc
  LIBS ctab_runtime_testlib)

ctab_add_test(ctab_runtime_fast_query_test
  SOURCES fast_query_test.cc
  LIBS ctab_runtime_testlib)
