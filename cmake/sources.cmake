# The library's sources in three groups, with absolute paths, so that a project that builds part
# of it (tests/fuzz: the readers and the two base solvers) lists nothing twice.
set(_lbmpc_src ${CMAKE_CURRENT_LIST_DIR}/../src)

# The embeddable core (docs/embedded.md): the sparse interior point and the Riccati paths of the
# automatic solver, with their problem, step and settings types; no exceptions, RTTI or iostreams.
# The interior point with the types first (what the fuzzers need), then the Riccati paths.
set(LBMPC_IPM_SOURCES
  ${_lbmpc_src}/problem.cpp
  ${_lbmpc_src}/step_data.cpp
  ${_lbmpc_src}/settings.cpp
  ${_lbmpc_src}/status.cpp
  ${_lbmpc_src}/sparse_ipm.cpp
  ${_lbmpc_src}/ipm/engine_dynamic_double.cpp
  ${_lbmpc_src}/ipm/engine_dynamic_float.cpp
  ${_lbmpc_src}/ipm/engine_10x3_double.cpp
  ${_lbmpc_src}/ipm/engine_10x3_float.cpp)
set(LBMPC_CORE_SOURCES
  ${LBMPC_IPM_SOURCES}
  ${_lbmpc_src}/auto/lq_active_set_dynamic.cpp
  ${_lbmpc_src}/auto/lq_active_set_10x3.cpp)

# With the core: the file readers and writers and the dense active set (the fuzzers link these
# and the interior point).
set(LBMPC_READER_SOURCES
  ${_lbmpc_src}/error.cpp
  ${_lbmpc_src}/io/json_io.cpp
  ${_lbmpc_src}/io/bin_io.cpp
  ${_lbmpc_src}/io/embedded_header.cpp
  ${_lbmpc_src}/dense/condensed_qp.cpp
  ${_lbmpc_src}/dense/goldfarb_idnani.cpp
  ${_lbmpc_src}/dense/dense_active_set.cpp)

# The rest of the full library: auto, the safe controller, the quadrotor, scenarios, learning,
# simulation and design.
set(LBMPC_TOOL_SOURCES
  ${_lbmpc_src}/solver.cpp
  ${_lbmpc_src}/solver_flags.cpp
  ${_lbmpc_src}/safe_controller.cpp
  ${_lbmpc_src}/build_info.cpp
  ${_lbmpc_src}/auto/auto_solver.cpp
  ${_lbmpc_src}/quadrotor.cpp
  ${_lbmpc_src}/scenario.cpp
  ${_lbmpc_src}/learning/oracle.cpp
  ${_lbmpc_src}/learning/rls_oracle.cpp
  ${_lbmpc_src}/learning/ekf_oracle.cpp
  ${_lbmpc_src}/sim/linear_plant.cpp
  ${_lbmpc_src}/sim/quadrotor_plant.cpp
  ${_lbmpc_src}/sim/simulation.cpp
  ${_lbmpc_src}/sim/kalman_estimator.cpp
  ${_lbmpc_src}/sim/flight.cpp
  ${_lbmpc_src}/sim/flight_json.cpp
  ${_lbmpc_src}/sim/system.cpp
  ${_lbmpc_src}/sim/system_json.cpp
  ${_lbmpc_src}/sim/system_plant.cpp
  ${_lbmpc_src}/design/lp.cpp
  ${_lbmpc_src}/design/row_lp.cpp
  ${_lbmpc_src}/design/polytope.cpp
  ${_lbmpc_src}/design/lqr.cpp
  ${_lbmpc_src}/design/steady_state.cpp
  ${_lbmpc_src}/design/terminal_set.cpp
  ${_lbmpc_src}/design/spec.cpp
  ${_lbmpc_src}/design/design.cpp
  ${_lbmpc_src}/design/guarantee.cpp
  ${_lbmpc_src}/design/soft_weights.cpp)
