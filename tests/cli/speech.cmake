# cmake -DCLI=<listener-cli> -DMODEL=<models/studio.lsm> -DSCRIPT=<scripts/make-speech>
#       -DWORK=<dir> -P speech.cmake
# Recorded speech (issue 16, "Real speech"). scripts/make-speech speaks 3 monologues in voices
# the training recordings never use, each in a room (background noise, reverberation), and
# turns them into conversations with a planted listener; the shipped model must answer their
# pauses: nod-after-pause AUC >= MIN_AUC in every one. Then `synth --recordings` lets two of
# those recordings speak for half of a small corpus' training conversations.
set(MIN_AUC 0.75)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${CMAKE_COMMAND} -E env LISTENER_CLI=${CLI}
                        ${SCRIPT} --out ${WORK}/speech --count 3 --voices test --seed 1001
                        --conversations
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "make-speech failed (${rc}): ${out} ${err}")
endif()
foreach(n 000 001 002)
  foreach(f speech_${n}.wav conv_${n}/events.json conv_${n}/speaker_motion.npy)
    if(NOT EXISTS ${WORK}/speech/${f})
      message(FATAL_ERROR "make-speech did not write ${f}")
    endif()
  endforeach()
endforeach()

execute_process(COMMAND ${CLI} eval --conversations ${WORK}/speech --model ${MODEL} -n 3
                        --baselines none --bootstrap 0 -o ${WORK}/cues
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "eval failed (${rc}): ${out} ${err}")
endif()
file(READ ${WORK}/cues/cues.json report)
string(JSON rows LENGTH "${report}" rows)
math(EXPR last "${rows} - 1")
set(checked 0)
foreach(i RANGE ${last})
  string(JSON cue GET "${report}" rows ${i} cue)
  string(JSON response GET "${report}" rows ${i} response)
  string(JSON subset GET "${report}" rows ${i} subset)
  if(NOT (cue STREQUAL "pause_onset" AND response STREQUAL "nod" AND subset STREQUAL "all"))
    continue()
  endif()
  string(JSON name GET "${report}" rows ${i} methods 1 method)
  if(NOT name STREQUAL "Ours")
    message(FATAL_ERROR "the pause x nod row's second method is ${name}, not Ours")
  endif()
  string(JSON convs LENGTH "${report}" rows ${i} methods 1 per_conversation)
  math(EXPR lastConv "${convs} - 1")
  foreach(c RANGE ${lastConv})
    string(JSON auc GET "${report}" rows ${i} methods 1 per_conversation ${c} auc value)
    string(JSON id GET "${report}" rows ${i} methods 1 per_conversation ${c} conversation)
    message(STATUS "${id}: nod after pause AUC ${auc}")
    if(auc LESS ${MIN_AUC})
      message(FATAL_ERROR "${id}: the model answers the pauses of recorded speech with AUC "
                          "${auc} < ${MIN_AUC} (${WORK}/cues/cues.md)")
    endif()
    math(EXPR checked "${checked} + 1")
  endforeach()
endforeach()
if(NOT checked EQUAL 3)
  message(FATAL_ERROR "expected 3 conversations in the pause x nod row, found ${checked}")
endif()

execute_process(COMMAND ${CLI} synth --out ${WORK}/corpus --seed 2 --train-conversations 4
                        --test-conversations 1 --seconds 20 --recordings ${WORK}/speech
                        --recording-share 0.5
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "synth --recordings failed (${rc}): ${out} ${err}")
endif()
if(NOT out MATCHES "2 of the train conversations are spoken by the 3 recordings")
  message(FATAL_ERROR "synth --recordings said: ${out}")
endif()
file(READ ${WORK}/corpus/conversations/train/conv_003/events.json events)
string(JSON recording GET "${events}" recording)
if(NOT recording STREQUAL "speech_001.wav")
  message(FATAL_ERROR "train/conv_003 should be spoken by speech_001.wav, found '${recording}'")
endif()
# A recording shorter than a window is refused by name.
execute_process(COMMAND sox ${WORK}/speech/speech_000.wav ${WORK}/short.wav trim 0 1)
execute_process(COMMAND ${CLI} synth --out ${WORK}/bad --train-conversations 2 --test-conversations 0
                        --recordings ${WORK}/short.wav
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0 OR NOT err MATCHES "short.wav")
  message(FATAL_ERROR "a 1 s recording should be refused by name (${rc}): ${err}")
endif()
