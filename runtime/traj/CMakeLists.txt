# fmtraj: the TCP trajectory as Hermite nodes on R^3 x SO(3) (paper §3,
# docs/trajectory.md), built from a job's tool path or read from a node
# file.  Below: job (tool paths), base (errors, YAML, outputs, se3).
file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fmtraj STATIC ${SRC})
target_include_directories(fmtraj PUBLIC ${PROJECT_SOURCE_DIR}/runtime)
target_link_libraries(fmtraj PUBLIC fmjob fmbase PRIVATE m)
