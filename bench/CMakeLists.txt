# Benchmarks: built with the project, run by hand or by scripts/bench.sh,
# never as timed tests.
file(GLOB FM_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
foreach(src ${FM_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE fmrt)
endforeach()
