# fmcomp: trajectory compensation by repeated coupled simulations
# (mirroring, repositioning, insertion, L-BFGS / Gauss-Newton optimisation).
# Below: sim and everything under it.
find_package(NLopt REQUIRED)
find_package(Threads REQUIRED)
file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fmcomp STATIC ${SRC})
target_include_directories(fmcomp PUBLIC ${PROJECT_SOURCE_DIR}/runtime)
target_link_libraries(fmcomp PUBLIC fmsim fmtraj fmjob fmmill fmload fmbase
                      PRIVATE NLopt::nlopt Threads::Threads ${LAPACK_LIBRARIES} m)
