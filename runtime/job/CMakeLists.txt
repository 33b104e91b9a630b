# fmjob: milling jobs (docs/job-format.md), tool paths and G-code.
# Below: mill (tool, material), base.
file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fmjob STATIC ${SRC})
target_include_directories(fmjob PUBLIC ${PROJECT_SOURCE_DIR}/runtime)
target_link_libraries(fmjob PUBLIC fmmill fmbase PRIVATE m)
