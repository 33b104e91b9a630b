# Every tests/test_*.c is one cmocka executable and one CTest test.
# tests/support/*.c are helpers linked into all of them.
pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
file(GLOB FM_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.c)
add_library(fmtestsupport STATIC ${FM_TEST_SUPPORT})
target_include_directories(fmtestsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(fmtestsupport PUBLIC fmstages PkgConfig::CMOCKA)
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

# command-line tests: tests/cli/*.sh run the real executable
file(GLOB FM_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(sh ${FM_CLI_TESTS})
  get_filename_component(name ${sh} NAME_WE)
  add_test(NAME cli_${name} COMMAND bash ${sh})
  set_tests_properties(cli_${name} PROPERTIES
    ENVIRONMENT "FM_SOURCE_DIR=${PROJECT_SOURCE_DIR};FM_FLEXMILL=$<TARGET_FILE:flexmill>;FM_BINARY_DIR=${PROJECT_BINARY_DIR}"
    TIMEOUT 300)
endforeach()
