# fmmillrun: a job milled by an ideally stiff machine (`flexmill mill`).
file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fmmillrun STATIC ${SRC})
target_include_directories(fmmillrun PUBLIC ${PROJECT_SOURCE_DIR}/runtime)
target_link_libraries(fmmillrun PUBLIC fmjob fmmill fmbase PRIVATE m)
