# C++ programs using flexmill: the generated TX200 code linked statically
# (compiled as C, declared through generated/tx200.h's extern "C"), with
# the parameter defaults it exports, against the runtime's own model.
# The installed library's C++ use is tests/cli/install.sh's.
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

add_library(fmtx200_static STATIC ${PROJECT_SOURCE_DIR}/generated/tx200.c)
target_include_directories(fmtx200_static PUBLIC ${PROJECT_SOURCE_DIR}/generated)

add_executable(test_cxx_generated test_cxx_generated.cpp)
target_link_libraries(test_cxx_generated PRIVATE fmtx200_static fmstages)
# beside the other tests, where scripts/valgrind.sh finds it
set_target_properties(test_cxx_generated PROPERTIES
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
add_test(NAME test_cxx_generated COMMAND test_cxx_generated)
set_tests_properties(test_cxx_generated PROPERTIES
  ENVIRONMENT "FM_SOURCE_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 120)
