# fmctrl: the controller's view, on the rigid model: second-order inverse
# kinematics and the computed-torque law.  Below: load, traj, base.
file(GLOB SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fmctrl STATIC ${SRC})
target_include_directories(fmctrl PUBLIC ${PROJECT_SOURCE_DIR}/runtime)
target_link_libraries(fmctrl PUBLIC fmload fmtraj fmbase PRIVATE ${LAPACK_LIBRARIES} m)
