# Every tests/test_*.c is one cmocka executable and one CTest test.
# tests/support/*.c are helpers linked into all of them.
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
file(GLOB FM_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.c)
add_library(fmtestsupport STATIC ${FM_TEST_SUPPORT})
target_include_directories(fmtestsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(fmtestsupport PUBLIC fmstages PkgConfig::CMOCKA
                      ${LAPACK_LIBRARIES}) # Cholesky checks of M
# tests that drive libtcc directly need its run-time directory
target_compile_definitions(fmtestsupport PUBLIC FM_TCC_LIB_DIR="${TCC_LIB_DIR}")

file(GLOB FM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${FM_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE fmtestsupport)
  add_test(NAME ${name} COMMAND ${name})
  # tests find models/, jobs/ and generated/ through these
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "FM_SOURCE_DIR=${PROJECT_SOURCE_DIR};FM_FLEXMILL=$<TARGET_FILE:flexmill>;FM_BINARY_DIR=${PROJECT_BINARY_DIR}"
    TIMEOUT 300)
endforeach()

# test_generated also links the committed generated/*.c, compiled by the
# system compiler (-pedantic too: docs/generated-code.md promises a clean
# build) and a table of their kernels written from the file names.  No
# debug info and no sanitizers for these files: they are straight-line
# code, and ASan makes gcc take 50 s over chain40.c instead of 7.
file(GLOB FM_GENERATED_C CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/generated/*.c)
set(FM_KERNELS mass h F_gravity F_spring tcp_pose J_tcp Jdqd_tcp com mass_h)
set(FM_GEN_INCLUDES "")
set(FM_GEN_ROWS "")
foreach(c ${FM_GENERATED_C})
  get_filename_component(g ${c} NAME_WE)
  string(APPEND FM_GEN_INCLUDES "#include \"${g}.h\"\n")
  string(APPEND FM_GEN_ROWS "    {\"${g}\", ${g}_NDOF, ${g}_NBODY, ${g}_NWORK, ${g}_NPARAM, {\n")
  foreach(k ${FM_KERNELS})
    string(APPEND FM_GEN_ROWS "        {\"${k}\", ${g}_${k}, ${g}_NOUT_${k}},\n")
  endforeach()
  string(APPEND FM_GEN_ROWS "    }},\n")
endforeach()
set(FM_GEN_TABLE ${CMAKE_CURRENT_BINARY_DIR}/generated_table.c)
file(CONFIGURE OUTPUT ${FM_GEN_TABLE} @ONLY CONTENT
"/* written by tests/CMakeLists.txt from the files in generated/ */
#include \"gentable.h\"
@FM_GEN_INCLUDES@
const fm_gen_file fm_gen_files[] = {
@FM_GEN_ROWS@};
const int fm_gen_nfiles = sizeof fm_gen_files / sizeof fm_gen_files[0];
")
add_library(fmgenerated OBJECT ${FM_GENERATED_C})
get_target_property(fm_gen_opts fmgenerated COMPILE_OPTIONS)
list(FILTER fm_gen_opts EXCLUDE REGEX "sanitize|frame-pointer")
set_target_properties(fmgenerated PROPERTIES COMPILE_OPTIONS
                      "${fm_gen_opts};-pedantic;-g0")
target_sources(test_generated PRIVATE $<TARGET_OBJECTS:fmgenerated> ${FM_GEN_TABLE})
target_include_directories(test_generated PRIVATE ${PROJECT_SOURCE_DIR}/generated)

# test_oom makes allocations fail: every malloc, calloc and realloc of the
# code linked in goes through its wrappers
target_link_options(test_oom PRIVATE -Wl,--wrap=malloc -Wl,--wrap=calloc
                    -Wl,--wrap=realloc)

# command-line tests: tests/cli/*.sh run the real executable
file(GLOB FM_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(sh ${FM_CLI_TESTS})
  get_filename_component(name ${sh} NAME_WE)
  add_test(NAME cli_${name} COMMAND bash ${sh})
  set_tests_properties(cli_${name} PROPERTIES
    ENVIRONMENT "FM_SOURCE_DIR=${PROJECT_SOURCE_DIR};FM_FLEXMILL=$<TARGET_FILE:flexmill>;FM_BINARY_DIR=${PROJECT_BINARY_DIR}"
    TIMEOUT 300)
endforeach()

# C++ use of the generated code (tests/cxx/)
add_subdirectory(cxx)
