# A project outside flexmill that finds the installed package:
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=PREFIX
# (tests/cli/install.sh; the same sources also build through pkg-config)
cmake_minimum_required(VERSION 3.25)
project(flexmill_consumer LANGUAGES C CXX)
find_package(flexmill 0.1 REQUIRED)

add_compile_options(-Wall -Wextra -Werror)
add_executable(consumer_c consumer.c)
target_link_libraries(consumer_c PRIVATE flexmill::flexmill)
set_target_properties(consumer_c PROPERTIES C_STANDARD 11)
add_executable(consumer_cxx consumer.cpp)
target_link_libraries(consumer_cxx PRIVATE flexmill::flexmill)
set_target_properties(consumer_cxx PROPERTIES CXX_STANDARD 17)
# every object of the archive, linked with what the package lists: a
# dependency missing from cmake/package.cmake fails to link here
add_executable(consumer_whole consumer.c)
target_link_libraries(consumer_whole PRIVATE
                      "$<LINK_LIBRARY:WHOLE_ARCHIVE,flexmill::flexmill>")
set_target_properties(consumer_whole PROPERTIES C_STANDARD 11)
# the shipped models, where the package says they are
file(WRITE ${CMAKE_BINARY_DIR}/datadir.txt "${flexmill_DATADIR}\n")
