# fmmill: the milling process model (dexel stock, cutting forces, chip
# memory, materials).  Knows nothing about robots: below it is base only.
file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fmmill STATIC ${SRC})
target_include_directories(fmmill PUBLIC ${PROJECT_SOURCE_DIR}/runtime)
target_link_libraries(fmmill PUBLIC fmbase PRIVATE m)
