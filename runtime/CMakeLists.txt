# The runtime: one static library per stage folder, in pipeline order.
# Each stage includes only what is below it, with path-qualified includes
# relative to runtime/ ("mill/stock.h") or to the top ("base/out.h",
# "generator/topo.h"); tests/layering.sh checks the order.
#   load/     generated C -> compiled kernels, fm_model, fm_data  (fmload)
#   mill/     dexel workpiece, cutting forces; knows no robot     (fmmill)
#   job/      milling jobs, tool paths, G-code                    (fmjob)
#   millrun/  a job milled by an ideally stiff machine            (fmmillrun)
#   traj/     Hermite nodes on SO(3)/R^3                          (fmtraj)
#   cli/      the `flexmill` executable: front-ends of every stage
foreach(stage load mill job millrun traj ctrl sim comp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
    list(APPEND FM_STAGE_LIBS fm${stage})
  endif()
endforeach()
# every stage at once, for the executable, the tests and the benchmarks
add_library(fmstages INTERFACE)
target_link_libraries(fmstages INTERFACE ${FM_STAGE_LIBS})

file(GLOB FM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.c)
add_executable(flexmill ${FM_CLI_SOURCES})
# `flexmill --version` and `flexmill bench` print the build type and flags
target_compile_definitions(flexmill PRIVATE ${FM_BUILD_INFO})
target_include_directories(flexmill PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(flexmill PRIVATE fmstages ${LAPACK_LIBRARIES}) # inspect --stiffness
# build/flexmill, where the README and scripts expect it
set_target_properties(flexmill PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
