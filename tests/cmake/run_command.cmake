# run(COMMAND ARGS...) for the test scripts: fails the test with the command's output when it fails, and
# leaves its standard output in `last_output`.
#
# Under SANITIZE=1, LeakSanitizer's leak check at a process's exit can itself crash ("Tracer caught signal
# 11 … LeakSanitizer has encountered a fatal error", google/sanitizers#1353: intermittent, while worker
# threads exit, seen on kiln bake under a loaded -j 2 test run): that failure, and only it, is run once
# more. A leak report, or any other failure, fails at once.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 AND "${out}${err}" MATCHES "LeakSanitizer has encountered a fatal error"
     AND NOT "${out}${err}" MATCHES "detected memory leaks")
    message(STATUS "LeakSanitizer's tracer crashed (not a leak): running once more: ${ARGN}")
    execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  endif()
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
