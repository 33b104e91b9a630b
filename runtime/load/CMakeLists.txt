# fmload: compile generated code (libtcc, or the system compiler) into an
# fm_model, and the fm_data that evaluates it.  Below: generator, base.
file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fmload STATIC ${SRC})
target_include_directories(fmload PUBLIC ${PROJECT_SOURCE_DIR}/runtime
                           PRIVATE ${TCC_INCLUDE_DIR})
target_compile_definitions(fmload PRIVATE FM_TCC_LIB_DIR="${TCC_LIB_DIR}"
                                          FM_SYSTEM_CC="${CMAKE_C_COMPILER}")
target_link_libraries(fmload PUBLIC fmgen fmbase PRIVATE ${TCC_LIBRARY} dl m)
