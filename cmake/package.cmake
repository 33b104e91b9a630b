# The installed flexmill (`cmake --install BUILD [--prefix DIR]`):
#   bin/flexmill                        the executable
#   lib/libflexmill.a                   every library of the pipeline in one
#                                       archive (static: libtcc.a is not PIC)
#   include/flexmill/flexmill.h         the public API, and the headers it
#   include/flexmill/base/base.h        includes, at their include paths
#   lib/pkgconfig/flexmill.pc           pkg-config --static --cflags --libs
#   lib/cmake/flexmill/                 find_package(flexmill) -> flexmill::flexmill
#   share/flexmill/{models,jobs}        the shipped models, materials and jobs
#   share/doc/flexmill/                 README.md and docs/
# The templates of the generated code are embedded in the library.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# one version: the project's, which flexmill.h states as FM_VERSION
file(STRINGS ${PROJECT_SOURCE_DIR}/runtime/flexmill.h FM_VERSION_LINE
     REGEX "^#define FM_VERSION ")
if(NOT FM_VERSION_LINE MATCHES "\"${PROJECT_VERSION}\"")
  message(FATAL_ERROR "flexmill.h says '${FM_VERSION_LINE}', the project "
          "VERSION is ${PROJECT_VERSION}: make them agree")
endif()

#---- what a program linking libflexmill.a needs besides it ----
# A stage that links a new outside library adds it here, once: the .pc
# file and the CMake package are both made from these lists.
#   FM_DEPS_PC    pkg-config modules (Requires.private; the CMake package
#                 imports them through pkg_check_modules)
#   FM_DEPS_LIBS  plain libraries without pkg-config (Libs.private; the
#                 CMake package finds each with find_library, but dl and m)
# libtcc has no .pc, SUNDIALS only a CMake package (IDA: runtime/sim);
# NLopt (runtime/comp) has both; blas for dtrsv (runtime/sim).
# tests/cli/install.sh links every object
# of the archive with exactly these, so a missing entry fails there.
set(FM_DEPS_PC yaml-0.1 libxml-2.0 lapack blas nlopt)
set(FM_DEPS_LIBS sundials_ida tcc dl m)
set(FM_DEPS_LINK_OPTIONS "")
if(FM_SANITIZE)
  # the objects call the sanitizers' run-time
  set(FM_DEPS_LINK_OPTIONS -fsanitize=address,undefined)
endif()

#---- libflexmill.a: the objects of every library ----
set(FM_LIB_PARTS fmbase fmgen)
get_target_property(FM_STAGE_PARTS fmstages INTERFACE_LINK_LIBRARIES)
foreach(lib ${FM_STAGE_PARTS})
  if(TARGET ${lib})
    list(APPEND FM_LIB_PARTS ${lib})
  endif()
endforeach()
set(FM_LIB_OBJECTS "")
foreach(lib ${FM_LIB_PARTS})
  list(APPEND FM_LIB_OBJECTS $<TARGET_OBJECTS:${lib}>)
endforeach()
add_library(libflexmill STATIC ${FM_LIB_OBJECTS})
set_target_properties(libflexmill PROPERTIES OUTPUT_NAME flexmill
                      ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

#---- the public headers: flexmill.h and what it includes, recursively ----
# (path-qualified includes resolve against the top or runtime/)
set(FM_PUBLIC_HEADERS "")
set(todo flexmill.h)
while(todo)
  list(POP_FRONT todo h)
  if(h IN_LIST FM_PUBLIC_HEADERS)
    continue()
  endif()
  if(EXISTS ${PROJECT_SOURCE_DIR}/runtime/${h})
    set(file ${PROJECT_SOURCE_DIR}/runtime/${h})
  elseif(EXISTS ${PROJECT_SOURCE_DIR}/${h})
    set(file ${PROJECT_SOURCE_DIR}/${h})
  else()
    message(FATAL_ERROR "public header ${h}: not found")
  endif()
  list(APPEND FM_PUBLIC_HEADERS ${h})
  get_filename_component(dir ${h} DIRECTORY)
  install(FILES ${file} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/flexmill/${dir})
  file(STRINGS ${file} incs REGEX "^#include \"")
  foreach(inc ${incs})
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" inc "${inc}")
    list(APPEND todo ${inc})
  endforeach()
endwhile()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/runtime/flexmill.h)

# the installed flexmill finds the shipped models and jobs by their bare
# names (`flexmill eval tx200`) relative to its own place
file(RELATIVE_PATH FM_REL_DATADIR /p/${CMAKE_INSTALL_BINDIR}
     /p/${CMAKE_INSTALL_DATADIR}/flexmill)
target_compile_definitions(flexmill PRIVATE FM_REL_DATADIR="${FM_REL_DATADIR}")

#---- install ----
install(TARGETS flexmill RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS libflexmill ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/flexmill/models)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/jobs/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/flexmill/jobs)
install(FILES ${PROJECT_SOURCE_DIR}/README.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/
        DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

# pkg-config
list(JOIN FM_DEPS_PC " " FM_PC_REQUIRES)
set(FM_PC_LIBS "")
foreach(l ${FM_DEPS_LIBS})
  string(APPEND FM_PC_LIBS " -l${l}")
endforeach()
foreach(o ${FM_DEPS_LINK_OPTIONS})
  string(APPEND FM_PC_LIBS " ${o}")
endforeach()
# relocatable: the prefix is found from the .pc file's own place, so that
# `cmake --install --prefix DIR` and a moved tree both work
file(RELATIVE_PATH FM_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" FM_PC_TO_PREFIX "${FM_PC_TO_PREFIX}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/flexmill.pc.in
               ${PROJECT_BINARY_DIR}/flexmill.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/flexmill.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# CMake package: relocatable (paths relative to the config file)
set(FM_INCLUDE_DIR ${CMAKE_INSTALL_INCLUDEDIR}/flexmill)
set(FM_LIB_FILE ${CMAKE_INSTALL_LIBDIR}/libflexmill.a)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/flexmillConfig.cmake.in
  ${PROJECT_BINARY_DIR}/flexmillConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexmill
  PATH_VARS FM_INCLUDE_DIR FM_LIB_FILE)
# 0.x: a minor version may change the API
write_basic_package_version_file(${PROJECT_BINARY_DIR}/flexmillConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/flexmillConfig.cmake
              ${PROJECT_BINARY_DIR}/flexmillConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexmill)
