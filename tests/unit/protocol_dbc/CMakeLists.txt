# The DBC agrees with the firmware: a log of firmware-encoded frames decodes, with
# canmatrix and docs/formation.dbc, to the values that were encoded; and the committed
# DBC is what host_sim/tools/gen_dbc.py generates. Needs Debian's /usr/bin/python3 with
# python3-can and python3-canmatrix.
add_executable(gen_protocol_log gen_protocol_log.cpp)
target_link_libraries(gen_protocol_log PRIVATE formation_core formation_warnings)

set(_py /usr/bin/python3)
add_test(NAME protocol_dbc_decode
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/test_dbc_decode.py
          --gen $<TARGET_FILE:gen_protocol_log>
          --dbc ${CMAKE_SOURCE_DIR}/docs/formation.dbc
          --workdir ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME protocol_dbc_up_to_date
  COMMAND ${_py} ${CMAKE_SOURCE_DIR}/host_sim/tools/gen_dbc.py --check
          --output ${CMAKE_SOURCE_DIR}/docs/formation.dbc)
set_tests_properties(protocol_dbc_decode protocol_dbc_up_to_date PROPERTIES LABELS "unit;python")
add_test(NAME protocol_bus_budget
  COMMAND ${_py} ${CMAKE_SOURCE_DIR}/host_sim/tools/bus_budget.py --verify
          --check-doc ${CMAKE_SOURCE_DIR}/docs/protocol.md)
set_tests_properties(protocol_bus_budget PROPERTIES LABELS "unit;python")
