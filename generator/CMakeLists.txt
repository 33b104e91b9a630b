# fmgen: the symbolic engine, the model readers and the emitter.
# Depends on the base layer only.  The templates are embedded at build time
# so that the generator needs no file beside the executable.
file(GLOB FMGEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
file(GLOB FM_TEMPLATES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/templates/*.in)

set(EMBED_C ${CMAKE_CURRENT_BINARY_DIR}/templates_embed.c)
add_custom_command(
  OUTPUT ${EMBED_C}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBED_C} -DDIR=${PROJECT_SOURCE_DIR}/templates
          -P ${PROJECT_SOURCE_DIR}/scripts/embed-templates.cmake
  DEPENDS ${FM_TEMPLATES} ${PROJECT_SOURCE_DIR}/scripts/embed-templates.cmake
  COMMENT "Embedding templates/")

add_library(fmgen STATIC ${FMGEN_SOURCES} ${EMBED_C})
# path-qualified includes: "generator/topo.h"
target_include_directories(fmgen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fmgen PUBLIC fmbase
                      PRIVATE LibXml2::LibXml2 m)
# the generated constants are folded here: exact IEEE arithmetic, never a
# fused multiply-add that a -march with FMA would allow, so generated/ is
# the same bytes on every machine (no LAPACK either: dyn_mass.c has its
# own 3x3 eigen-decomposition)
target_compile_options(fmgen PRIVATE -ffp-contract=off)
