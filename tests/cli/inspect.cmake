# cmake -DCLI=<listener-cli> -DMODEL=<bundle> -DWORK=<dir> -P inspect.cmake   (needs an X display)
# listener-cli inspect end to end on the shipped model and a small synthetic corpus: the report
# folder holds report.md with all its sections, usage.png, map.png, contact-sheet.png and
# atlas.json; --no-render leaves the sheet out; errors name the file.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${CLI} synth --out ${WORK}/corpus --seed 3 --train-conversations 1
                        --test-conversations 1 --seconds 20
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "synth failed (${rc}): ${out} ${err}")
endif()

execute_process(COMMAND ${CLI} inspect --model ${MODEL} --data ${WORK}/corpus --out ${WORK}/report
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "inspect failed (${rc}): ${out} ${err}")
endif()
message(STATUS "${out}")
foreach(f report.md usage.png map.png contact-sheet.png atlas.json)
  if(NOT EXISTS ${WORK}/report/${f})
    message(FATAL_ERROR "inspect wrote no ${f}: ${out}")
  endif()
endforeach()
file(READ ${WORK}/report/report.md md)
foreach(part "# Codebook report" "## Usage" "## Map" "## Contact sheet" "## Codes" "## Speaker contexts"
             "perplexity" "Decode/re-encode")
  string(FIND "${md}" "${part}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "report.md lacks '${part}'")
  endif()
endforeach()
foreach(part "decode/re-encode" "windows, perplexity" "inspect took")
  string(FIND "${out}" "${part}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "inspect printed no '${part}': ${out}")
  endif()
endforeach()

# Without data or rendering: a report without usage or sheet.
execute_process(COMMAND ${CLI} inspect --model ${MODEL} --no-render --out ${WORK}/bare
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${WORK}/bare/report.md OR EXISTS ${WORK}/bare/contact-sheet.png)
  message(FATAL_ERROR "inspect --no-render without data: rc ${rc}: ${out} ${err}")
endif()

# A file that is not a bundle: an error naming it.
file(WRITE ${WORK}/broken.lsm "not a zip")
execute_process(COMMAND ${CLI} inspect --model ${WORK}/broken.lsm --out ${WORK}/x
                RESULT_VARIABLE rc ERROR_VARIABLE err)
string(FIND "${err}" "broken.lsm" at)
if(rc EQUAL 0 OR at EQUAL -1)
  message(FATAL_ERROR "inspect with a broken bundle: rc ${rc}, ${err}")
endif()
message(STATUS "cli inspect checks passed")
