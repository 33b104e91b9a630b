# fmrt: everything after generation.  One folder per stage:
#   io/    errors, atomic output files, JSON (library fmio)
#   load/  compile generated code (libtcc, or the system compiler) -> fm_model
#   mill/  dexel workpiece, cutting forces, machined-surface error
#   cli/   the `flexmill` executable and its subcommands
# io/ is the base layer (errors, atomic files, JSON): library fmio, used by
# the generator as well
file(GLOB FMIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.c)
add_library(fmio STATIC ${FMIO_SOURCES})
target_include_directories(fmio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                                       ${CMAKE_CURRENT_SOURCE_DIR}/io)
target_link_libraries(fmio PUBLIC m)

file(GLOB FMRT_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/load/*.c
     ${CMAKE_CURRENT_SOURCE_DIR}/mill/*.c)
add_library(fmrt STATIC ${FMRT_SOURCES})
target_include_directories(fmrt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
    ${CMAKE_CURRENT_SOURCE_DIR}/io ${CMAKE_CURRENT_SOURCE_DIR}/load
    ${CMAKE_CURRENT_SOURCE_DIR}/mill ${TCC_INCLUDE_DIR})
target_compile_definitions(fmrt PRIVATE FM_TCC_LIB_DIR="${TCC_LIB_DIR}"
                                        FM_SYSTEM_CC="${CMAKE_C_COMPILER}")
target_link_libraries(fmrt PUBLIC fmgen ${TCC_LIBRARY} ${LAPACK_LIBRARIES} dl m)

file(GLOB FM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.c)
add_executable(flexmill ${FM_CLI_SOURCES})
target_include_directories(flexmill PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(flexmill PRIVATE fmrt)
# build/flexmill, where the README and scripts expect it
set_target_properties(flexmill PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
