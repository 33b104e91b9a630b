# fmbase: the layer below every stage.  Errors and the kernel contract
# (base.h), atomic output files and JSON (out.h), the strict YAML reader
# (yamlin.h), identifiers that may reach generated C (ident.h), the clock,
# SO(3)/SE(3) math (se3.h) and a parallel loop (par.h).  Knows nothing
# about robots or milling.
file(GLOB FMBASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(fmbase STATIC ${FMBASE_SOURCES})
# path-qualified includes: "base/out.h"
target_include_directories(fmbase PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(fmbase PUBLIC PkgConfig::YAML m Threads::Threads)
