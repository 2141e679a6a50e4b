# The examples (docs/getting-started.md). Each C++ program is built against
# lbmpc::lbmpc and run as a test; each Python twin is run as a test with Debian's /usr/bin/python3
# and the in-tree package (<build>/python) when the Python module is built.
set(_lbmpc_examples 01_single_solve 02_closed_loop 03_files)
set(_lbmpc_cpp_only_examples 04_own_plant_and_oracle)  # no Python twin
set(_lbmpc_python_only_examples 05_own_oracle_numpy)  # a Python learner (docs/systems.md)

foreach(example ${_lbmpc_examples} ${_lbmpc_cpp_only_examples})
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE lbmpc::lbmpc)
  target_compile_options(example_${example} PRIVATE -Wall -Wextra)
  add_test(NAME example_${example} COMMAND example_${example})
endforeach()

if(TARGET lbmpc_python)
  set(_lbmpc_example_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "PYTHONDONTWRITEBYTECODE=1")
  if(TARGET lbmpc_cli)
    list(APPEND _lbmpc_example_env "LBMPC_CLI=$<TARGET_FILE:lbmpc_cli>")
  endif()
  foreach(example ${_lbmpc_examples} ${_lbmpc_python_only_examples})
    add_test(NAME example_${example}_py COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/${example}.py)
    set_tests_properties(example_${example}_py PROPERTIES ENVIRONMENT "${_lbmpc_example_env}")
  endforeach()
endif()
