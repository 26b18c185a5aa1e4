# cmake -DCLI=<listener-cli> -DRECIPE=<models/configs/listening-concat.json> -DWORK=<dir> -P recipe_lags.cmake
# "Any planted policy" (issue 16): the shipped recipe, shortened (1500 VQ-VAE and 1500 predictor
# steps on 20 conversations), trained on two corpora whose planted listener nods 10 and 26 frames
# after a pause. The learned latency (median frames from pause onset to the generated nod, per-cue
# evaluation on each corpus' test conversations) must move with the planted one.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${CLI} synth --print-config OUTPUT_VARIABLE base RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "synth --print-config failed")
endif()
file(READ ${RECIPE} recipe)
string(JSON recipe SET "${recipe}" train vq_steps 1500)
string(JSON recipe SET "${recipe}" train predictor_steps 1500)
string(JSON recipe SET "${recipe}" train validate_every 500)
string(JSON recipe SET "${recipe}" train checkpoint_every 1500)
file(WRITE ${WORK}/recipe.json "${recipe}")
set(latencies "")
foreach(lag 10 26)
  string(JSON config SET "${base}" listener lag_mean_frames ${lag}.0)
  string(JSON config SET "${config}" listener p_nod 0.9)
  file(WRITE ${WORK}/synth${lag}.json "${config}")
  execute_process(COMMAND ${CLI} synth --config ${WORK}/synth${lag}.json --out ${WORK}/lag${lag}
                          --seed 3 --train-conversations 20 --test-conversations 2
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "synth (lag ${lag}) failed: ${err}")
  endif()
  execute_process(COMMAND ${CLI} train --data ${WORK}/lag${lag} --config ${WORK}/recipe.json
                          --out ${WORK}/lag${lag}.lsm
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "train (lag ${lag}) failed (${rc}): ${out} ${err}")
  endif()
  execute_process(COMMAND ${CLI} eval --conversations ${WORK}/lag${lag}/conversations/test
                          --model ${WORK}/lag${lag}.lsm -n 3 --baselines none --bootstrap 0
                          -o ${WORK}/cues${lag}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "eval (lag ${lag}) failed (${rc}): ${out} ${err}")
  endif()
  file(READ ${WORK}/cues${lag}/cues.json report)
  # The row of pause onsets x nod over all cues: GT first, then Ours.
  string(JSON rows LENGTH "${report}" rows)
  math(EXPR last "${rows} - 1")
  set(found FALSE)
  foreach(i RANGE ${last})
    string(JSON cue GET "${report}" rows ${i} cue)
    string(JSON response GET "${report}" rows ${i} response)
    string(JSON subset GET "${report}" rows ${i} subset)
    if(cue STREQUAL "pause_onset" AND response STREQUAL "nod" AND subset STREQUAL "all")
      string(JSON gt GET "${report}" rows ${i} methods 0 overall latency_median value)
      string(JSON ours GET "${report}" rows ${i} methods 1 overall latency_median value)
      string(JSON name GET "${report}" rows ${i} methods 1 method)
      set(found TRUE)
    endif()
  endforeach()
  if(NOT found OR NOT name STREQUAL "Ours")
    message(FATAL_ERROR "lag ${lag}: no pause_onset x nod row with Ours in ${WORK}/cues${lag}/cues.json")
  endif()
  message(STATUS "planted lag ${lag}: GT latency ${gt} frames, learned ${ours}")
  foreach(v gt ours)  # whole frames (math() has no fractions); a null latency means no nod
    if(NOT "${${v}}" MATCHES "^-?[0-9]+(\\.[0-9]*)?$")
      message(FATAL_ERROR "lag ${lag}: no ${v} latency (${${v}}): no nod after any pause")
    endif()
    string(REGEX REPLACE "\\..*$" "" ${v} "${${v}}")
  endforeach()
  # Within 8 frames of the corpus' own GT latency.
  math(EXPR diff "${ours} - ${gt}")
  if(diff GREATER 8 OR diff LESS -8)
    message(FATAL_ERROR "lag ${lag}: learned latency ${ours} frames, GT ${gt}: more than 8 apart")
  endif()
  list(APPEND latencies ${ours})
endforeach()
list(GET latencies 0 early)
list(GET latencies 1 late)
math(EXPR moved "${late} - ${early}")
# GT moves by about 15 frames; the learned latency must move by at least a third of that.
if(moved LESS 5)
  message(FATAL_ERROR "the learned latency did not follow the planted lag: ${early} -> ${late} frames")
endif()
message(STATUS "learned latency moved ${moved} frames (${early} -> ${late}) with the planted lag 10 -> 26")
