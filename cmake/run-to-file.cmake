# run-to-file.cmake -- cmake -DPROG=... -DARG=... -DOUT=... [-DHEAD=file] -P run-to-file.cmake:
# write HEAD (if given) and then PROG ARG's standard output to OUT; fail if PROG fails. The
# manual pages and the commented configuration are made this way from the programs' tables.
execute_process(COMMAND ${PROG} ${ARG} OUTPUT_VARIABLE text RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${PROG} ${ARG} failed (${rc})")
endif()
if(HEAD)
  file(READ ${HEAD} head)
  set(text "${head}${text}")
endif()
file(WRITE ${OUT} "${text}")
