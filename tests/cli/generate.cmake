# cmake -DCLI=<listener-cli> -DMODEL=<bundle> -DWORK=<dir> -P generate.cmake
# The model issue's acceptance path: three takes from the shipped model differ from each other,
# and the same command twice gives identical files.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${CLI} synth --out ${WORK}/corpus --seed 3 --train-conversations 0 --test-conversations 1 --seconds 10
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "synth failed: ${err}")
endif()
set(conv ${WORK}/corpus/conversations/test/conv_000)
foreach(run a b)
  execute_process(COMMAND ${CLI} generate --model ${MODEL} --audio ${conv}/speaker.wav
                          --speaker-motion ${conv}/speaker_motion.npy --out ${WORK}/${run}/listener.json
                          --samples 3 --seed 7
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "generate failed (${rc}): ${err}")
  endif()
endforeach()
foreach(take 1 2 3)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${WORK}/a/listener_take${take}.json
                          ${WORK}/b/listener_take${take}.json RESULT_VARIABLE same)
  if(NOT same EQUAL 0)
    message(FATAL_ERROR "take ${take} differs between two identical runs")
  endif()
endforeach()
file(READ ${WORK}/a/listener_take1.json t1)
file(READ ${WORK}/a/listener_take2.json t2)
file(READ ${WORK}/a/listener_take3.json t3)
if(t1 STREQUAL t2 OR t2 STREQUAL t3 OR t1 STREQUAL t3)
  message(FATAL_ERROR "takes are not different")
endif()
# The clip edges (docs/model.md, "Clip edges"): the model's own are held, and the provenance says
# so; --clip-edges mean (sessions 1-22) gives another take; an unknown value is refused.
string(JSON edges GET "${t1}" provenance clip_edges)
if(NOT edges STREQUAL "held")
  message(FATAL_ERROR "take 1's provenance.clip_edges is '${edges}', expected held")
endif()
execute_process(COMMAND ${CLI} generate --model ${MODEL} --audio ${conv}/speaker.wav
                        --speaker-motion ${conv}/speaker_motion.npy --out ${WORK}/mean.json
                        --seed 7 --clip-edges mean
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "generate --clip-edges mean failed (${rc}): ${err}")
endif()
file(READ ${WORK}/mean.json tm)
string(JSON edges GET "${tm}" provenance clip_edges)
string(JSON held_orient GET "${t1}" global_orient)
string(JSON mean_orient GET "${tm}" global_orient)
if(NOT edges STREQUAL "mean" OR held_orient STREQUAL mean_orient)
  message(FATAL_ERROR "--clip-edges mean: provenance '${edges}', or the same motion as held")
endif()
execute_process(COMMAND ${CLI} generate --model ${MODEL} --audio ${conv}/speaker.wav
                        --out ${WORK}/bad.json --clip-edges zero
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "clip-edges")
  message(FATAL_ERROR "--clip-edges zero was not refused (${rc}): ${err}")
endif()
# The written takes are valid FLAME JSON that info can read back.
execute_process(COMMAND ${CLI} info ${WORK}/a/listener_take2.json RESULT_VARIABLE rc OUTPUT_VARIABLE out)
string(FIND "${out}" "FLAME sequence JSON v1, 300 frames" at)
if(NOT rc EQUAL 0 OR at EQUAL -1)
  message(FATAL_ERROR "info on a take: ${out}")
endif()
# info describes a model bundle.
execute_process(COMMAND ${CLI} info ${MODEL} RESULT_VARIABLE rc OUTPUT_VARIABLE out)
string(FIND "${out}" "model bundle studio-" at)
if(NOT rc EQUAL 0 OR at EQUAL -1)
  message(FATAL_ERROR "info on the model: ${out}")
endif()
# A broken model file is refused with its name.
file(WRITE ${WORK}/broken.lsm "PK not really")
execute_process(COMMAND ${CLI} generate --model ${WORK}/broken.lsm --audio ${conv}/speaker.wav --out ${WORK}/x.json
                RESULT_VARIABLE rc ERROR_VARIABLE err)
string(FIND "${err}" "broken.lsm" at)
if(rc EQUAL 0 OR at EQUAL -1)
  message(FATAL_ERROR "generate with a broken model: rc ${rc}, ${err}")
endif()
# The face's temperature and guidance are for factored codes: the shipped model (one codebook) is
# refused with its name, before any work.
execute_process(COMMAND ${CLI} generate --model ${MODEL} --audio ${conv}/speaker.wav
                        --out ${WORK}/face.json --face-guidance-scale 0.5
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "studio.lsm: model .* has one codebook" OR EXISTS ${WORK}/face.json)
  message(FATAL_ERROR "--face-guidance-scale on a one-codebook model was not refused (${rc}): ${err}")
endif()
# Steering by intent over a range: the provenance records the strengths and the windows (whole
# windows covering 2-6 s); bad strengths are named.
execute_process(COMMAND ${CLI} generate --model ${MODEL} --audio ${conv}/speaker.wav
                        --speaker-motion ${conv}/speaker_motion.npy --out ${WORK}/steered.json
                        --seed 7 --steer nod=+1.5,calm=-0.5 --range 2:6
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "generate --steer failed (${rc}): ${err}")
endif()
file(READ ${WORK}/steered.json steered)
# Windows 6 and 7 of the per-window record: unsteered, then nod +1.5 and calm -0.5; 22 and 23
# the other way round.
string(FIND "${steered}" "\"intents\":[\"nod\",\"smile\",\"brow\",\"calm\"]" at)
string(FIND "${steered}" "[0.0,0.0,0.0,0.0],[1.5,0.0,0.0,-0.5]" at2)
string(FIND "${steered}" "[1.5,0.0,0.0,-0.5],[0.0,0.0,0.0,0.0]" at3)
if(at EQUAL -1 OR at2 EQUAL -1 OR at3 EQUAL -1)
  message(FATAL_ERROR "the steered take's provenance has no per-window steer record")
endif()
foreach(bad "wiggle=1" "nod=7" "nod" "nod=inf")
  execute_process(COMMAND ${CLI} generate --model ${MODEL} --audio ${conv}/speaker.wav
                          --speaker-motion ${conv}/speaker_motion.npy --out ${WORK}/bad.json
                          --steer ${bad} RESULT_VARIABLE rc ERROR_VARIABLE err)
  string(FIND "${err}" "--steer: '${bad}'" at)
  if(rc EQUAL 0 OR at EQUAL -1)
    message(FATAL_ERROR "generate --steer ${bad}: rc ${rc}, ${err}")
  endif()
endforeach()
message(STATUS "cli generate checks passed")
