# fmsim: the coupled simulation (flexible plant, controller, milling),
# integrated with SUNDIALS IDA.  Below: ctrl, traj, job, mill, load, base.
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS ida)
file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fmsim STATIC ${SRC})
target_include_directories(fmsim PUBLIC ${PROJECT_SOURCE_DIR}/runtime)
target_link_libraries(fmsim PUBLIC fmctrl fmtraj fmjob fmmill fmload fmbase
                      PRIVATE SUNDIALS::ida ${LAPACK_LIBRARIES} m)
