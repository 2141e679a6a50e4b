# Fails when the core library refers to iostreams or throws/catches exceptions itself.
# Usage: cmake -DNM=<nm> -DLIBRARY=<liblbmpc_core.a> -P check_core_symbols.cmake
execute_process(COMMAND ${NM} -C ${LIBRARY} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} failed on ${LIBRARY}")
endif()
foreach(pattern "std::cout" "std::cerr" "std::ios_base::Init" "basic_ostream" "basic_istream" "__cxa_throw"
                "__cxa_begin_catch" "typeinfo for lbmpc")
  string(FIND "${symbols}" "${pattern}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "lbmpc_core refers to '${pattern}'")
  endif()
endforeach()
string(LENGTH "${symbols}" size)
if(size LESS 1000)
  message(FATAL_ERROR "nm listed almost nothing for ${LIBRARY}: the check would prove nothing")
endif()
message(STATUS "lbmpc_core: no iostreams, no throw/catch, no RTTI of lbmpc types")
