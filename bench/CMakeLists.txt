# Benchmarks: built with the project, run by hand or by scripts/bench.sh,
# never as timed tests.  Each links only the stages it measures (bench_stock
# links the milling library alone, which tests/cli/layering.sh checks).
set(FM_BENCH_LIBS_bench_stock fmmill)
set(FM_BENCH_LIBS_bench_mill_vibrating fmmill)
set(FM_BENCH_LIBS_bench_mill fmmillrun)
file(GLOB FM_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
foreach(src ${FM_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # each benchmark prints the build type and flags it was built with
  target_compile_definitions(${name} PRIVATE ${FM_BUILD_INFO})
  if(DEFINED FM_BENCH_LIBS_${name})
    target_link_libraries(${name} PRIVATE ${FM_BENCH_LIBS_${name}})
  else()
    target_link_libraries(${name} PRIVATE fmstages)
  endif()
endforeach()
# bench_integrators compares IDA with CVODE and ARKODE (docs/integrators.md):
# the only program that links the two ODE solvers (never cvodes: it defines
# CVODE's symbols too)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS ida cvode arkode)
target_link_libraries(bench_integrators PRIVATE SUNDIALS::ida SUNDIALS::cvode
                      SUNDIALS::arkode ${LAPACK_LIBRARIES} m)
