# run(COMMAND ARGS...) for the test scripts: fails the test with the command's output when it fails, and
# leaves its standard output in `last_output`.
#
# Under SANITIZE=1, LeakSanitizer's leak check at a process's exit can itself crash ("Tracer caught signal
# 11 … LeakSanitizer has encountered a fatal error", google/sanitizers#1353: intermittent, while worker
# threads exit, seen on kiln bake under a loaded -j 2 test run, twice in a row once): that failure, and
# only it, is run again, up to three more times. A leak report, or any other failure, fails at once.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  foreach(again RANGE 1 3)
    if(rc EQUAL 0 OR NOT "${out}${err}" MATCHES "LeakSanitizer has encountered a fatal error"
       OR "${out}${err}" MATCHES "detected memory leaks")
      break()
    endif()
    message(STATUS "LeakSanitizer's tracer crashed (not a leak): running again (${again} of 3): ${ARGN}")
    execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  endforeach()
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
