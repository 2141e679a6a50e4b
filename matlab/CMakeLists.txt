# The MATLAB/Octave interface (docs/matlab.md): one MEX file, lbmpc_mex, built for Octave with
# Debian's mkoctfile (octave + liboctave-dev), beside the +lbmpc package in <build>/matlab, so
# `addpath('<build>/matlab')` is all a user needs. For MATLAB, docs/matlab.md gives the `mex` line.
find_program(LBMPC_MKOCTFILE mkoctfile)
if(NOT LBMPC_MKOCTFILE)
  if(LBMPC_BUILD_OCTAVE STREQUAL "ON")
    message(FATAL_ERROR "LBMPC_BUILD_OCTAVE=ON but mkoctfile was not found (apt-get install octave liboctave-dev)")
  endif()
  message(STATUS "lbmpc: mkoctfile not found, the Octave interface is not built")
  return()
endif()

set(_out ${CMAKE_BINARY_DIR}/matlab)
set(_mex ${_out}/lbmpc_mex.mex)
set(_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/gateway.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/convert.cpp
             ${CMAKE_CURRENT_SOURCE_DIR}/src/types.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/system_command.cpp)
get_filename_component(_glpk_dir ${GLPK_LIBRARY} DIRECTORY)  # mkoctfile takes -L/-l, not a .so path
get_target_property(_eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(_includes -I${PROJECT_SOURCE_DIR}/include)
foreach(dir ${_eigen_includes} ${GLPK_INCLUDE_DIR})
  list(APPEND _includes -I${dir})
endforeach()
# mkoctfile takes the compile flags from CXXFLAGS (it adds -fPIC and Octave's include paths);
# the static library is position-independent (POSITION_INDEPENDENT_CODE in the top CMakeLists).
file(MAKE_DIRECTORY ${_out}/obj)  # mkoctfile leaves its object files in the working directory
# With LBMPC_NATIVE the library's Eigen objects are laid out for -march=native: the MEX file must be too.
set(_mex_flags "-std=c++20 -O2 -DNDEBUG -Wall -Wextra")
if(LBMPC_NATIVE)
  string(APPEND _mex_flags " -march=native")
endif()
add_custom_command(OUTPUT ${_mex}
  COMMAND ${CMAKE_COMMAND} -E env "CXXFLAGS=${_mex_flags}"
          ${LBMPC_MKOCTFILE} --mex -o ${_mex} ${_includes} ${_sources} $<TARGET_FILE:lbmpc> -L${_glpk_dir} -lglpk
  WORKING_DIRECTORY ${_out}/obj
  DEPENDS ${_sources} ${CMAKE_CURRENT_SOURCE_DIR}/src/convert.hpp ${CMAKE_CURRENT_SOURCE_DIR}/src/system_command.hpp lbmpc
  IMPLICIT_DEPENDS CXX ${_sources}
  COMMENT "mkoctfile --mex lbmpc_mex"
  VERBATIM)
add_custom_target(lbmpc_octave ALL DEPENDS ${_mex})

# The package's .m files beside the MEX file.
file(GLOB_RECURSE _package_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/+lbmpc/*.m)
foreach(f ${_package_files})
  configure_file(${f} ${_out}/${f} COPYONLY)
endforeach()

include(GNUInstallDirs)
install(FILES ${_mex} DESTINATION ${CMAKE_INSTALL_DATADIR}/lbmpc/matlab)
install(DIRECTORY +lbmpc DESTINATION ${CMAKE_INSTALL_DATADIR}/lbmpc/matlab)

if(LBMPC_BUILD_TESTS AND TARGET lbmpc_cli)
  # tests/matlab/run_tests.m: the C++ reference cases, the closed loop, bad input, the example.
  add_test(NAME octave
    COMMAND octave --no-gui --no-window-system --norc --quiet --eval
            "addpath('${_out}'); addpath('${PROJECT_SOURCE_DIR}/tests/matlab'); run_tests('${PROJECT_SOURCE_DIR}', '$<TARGET_FILE:lbmpc_cli>')")
  set_tests_properties(octave PROPERTIES ENVIRONMENT "LBMPC_NO_PLOT=1")
endif()
