# @brief Runs fastddsgen on one IDL file and fails on any error it prints: fastddsgen 2.3.0 exits 0
# even after Java exceptions and parse errors.
execute_process(
  COMMAND ${FASTDDSGEN} -replace -cs -d ${OUT_DIR} -I ${IDL_DIR} ${IDL}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(NOT rc EQUAL 0 OR all MATCHES "ERROR|[Ee]rror:|Exception")
  message(FATAL_ERROR "fastddsgen failed on ${IDL} (exit ${rc}):\n${all}")
endif()
