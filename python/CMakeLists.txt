# The Python module `lbmpc` (pybind11 from Debian's pybind11-dev), built for Debian's /usr/bin/python3.
# The package lands in <build>/python/lbmpc (add <build>/python to PYTHONPATH to use it in-tree)
# and is installed to LBMPC_PYTHON_INSTALL_DIR, which Debian's python3 searches for /usr/local.
# Debian's interpreter (which has numpy, pytest, matplotlib), not a pyenv or venv one first on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

# NO_EXTRAS: no LTO, whose serial link step is slow on 2 cores; the module only forwards calls.
pybind11_add_module(lbmpc_python NO_EXTRAS
  src/module.cpp
  src/bind_problem.cpp
  src/bind_solvers.cpp
  src/bind_tools.cpp
    src/bind_system.cpp)
target_link_libraries(lbmpc_python PRIVATE lbmpc)
set_target_properties(lbmpc_python PROPERTIES
  OUTPUT_NAME _lbmpc
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/lbmpc)
target_compile_options(lbmpc_python PRIVATE -Wall -Wextra)

# The pure-Python part of the package beside the extension, and its type stubs
# (scripts/make_stubs.py writes them; py.typed tells type checkers to use them).
set(_lbmpc_campaign_files campaign/__init__.py campaign/__main__.py campaign/spec.py campaign/runner.py
    campaign/table.py campaign/plots.py)
set(_lbmpc_py_files __init__.py __init__.pyi system.py py.typed _lbmpc/__init__.pyi _lbmpc/quadrotor.pyi ${_lbmpc_campaign_files})
foreach(f ${_lbmpc_py_files})
  configure_file(lbmpc/${f} ${CMAKE_BINARY_DIR}/python/lbmpc/${f} COPYONLY)
endforeach()

set(LBMPC_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the Python package, relative to the prefix")
install(TARGETS lbmpc_python LIBRARY DESTINATION ${LBMPC_PYTHON_INSTALL_DIR}/lbmpc)
install(FILES lbmpc/__init__.py lbmpc/__init__.pyi lbmpc/system.py lbmpc/py.typed DESTINATION ${LBMPC_PYTHON_INSTALL_DIR}/lbmpc)
install(FILES lbmpc/_lbmpc/__init__.pyi lbmpc/_lbmpc/quadrotor.pyi DESTINATION ${LBMPC_PYTHON_INSTALL_DIR}/lbmpc/_lbmpc)
list(TRANSFORM _lbmpc_campaign_files PREPEND lbmpc/)
install(FILES ${_lbmpc_campaign_files} DESTINATION ${LBMPC_PYTHON_INSTALL_DIR}/lbmpc/campaign)

if(LBMPC_BUILD_TESTS AND LBMPC_BUILD_CLI)
  # The module as users import it (needs Debian's python3-pytest and python3-numpy).
  add_test(NAME python COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python PROPERTIES ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;LBMPC_CLI=$<TARGET_FILE:lbmpc_cli>;LBMPC_TEST_DATA=${PROJECT_SOURCE_DIR}/tests/data;PYTHONDONTWRITEBYTECODE=1")
  # Campaigns on a real Dask cluster (docs/campaigns.md; Debian's python3-distributed, python3-pandas).
  add_test(NAME campaign COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${PROJECT_SOURCE_DIR}/tests/campaign)
  set_tests_properties(campaign PROPERTIES ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;LBMPC_CLI=$<TARGET_FILE:lbmpc_cli>;PYTHONDONTWRITEBYTECODE=1")
  # The committed type stubs match the module (scripts/make_stubs.py, Debian's python3-mypy).
  add_test(NAME python_stubs COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/make_stubs.py --check)
  set_tests_properties(python_stubs PROPERTIES ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
  # `pip install .` into a fresh venv, packaging this build's extension (python3-venv, python3-setuptools).
  add_test(NAME python_pip_install COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${PROJECT_SOURCE_DIR}/tests/packaging/test_pip_install.py)
  set_tests_properties(python_pip_install PROPERTIES ENVIRONMENT
    "LBMPC_SOURCE_DIR=${PROJECT_SOURCE_DIR};LBMPC_CMAKE_BUILD_DIR=${CMAKE_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()
