# cmake -DCLI=<listener-cli> -DMODEL=<bundle> -DWORK=<dir> -P eval.cmake
# The evaluation issue's acceptance path on a tiny corpus: `listener-cli eval` with every
# baseline, two samples and two ablation bundles trained here for a handful of steps writes
# Table 1 and Table 2 (Markdown, CSV, JSON) and the TLCC plot; bad input fails with a message.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${CLI} synth --out ${WORK}/corpus --seed 4 --train-conversations 2
                        --test-conversations 1 --seconds 20
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "synth failed: ${err}")
endif()
# Tiny variants (Table 2 rows): audio only, and NoVQ with concatenated inputs.
set(tiny "\"vq\": {\"hidden\": 32, \"layers\": 1, \"heads\": 2, \"ffn\": 32, \"codebook_size\": 16, \"code_dim\": 16}")
set(tinyp "\"speaker_hidden\": 32, \"speaker_layers\": 1, \"speaker_heads\": 2, \"speaker_ffn\": 32, \"fusion_hidden\": 32, \"fusion_layers\": 1, \"fusion_heads\": 2, \"fusion_ffn\": 32")
file(WRITE ${WORK}/a.json "{\"base\": \"studio\", ${tiny}, \"predictor\": {\"speaker_input\": \"audio\", ${tinyp}}}")
file(WRITE ${WORK}/novq.json "{\"base\": \"studio\", ${tiny}, \"predictor\": {\"speaker_input\": \"concat\", \"no_vq\": true, ${tinyp}}}")
# a2: the audio-only variant again with another seed, a second bundle of the a row.
foreach(variant a novq a2)
  set(config ${variant})
  set(seed 1)
  if(variant STREQUAL "a2")
    set(config a)
    set(seed 2)
  endif()
  execute_process(COMMAND ${CLI} train --data ${WORK}/corpus --config ${WORK}/${config}.json
                          --out ${WORK}/${variant}.lsm --max-steps 3 --threads 1 --seed ${seed}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "train ${variant} failed (${rc}): ${out} ${err}")
  endif()
endforeach()
execute_process(COMMAND ${CLI} eval --model ${MODEL} --data ${WORK}/corpus --split test
                        --baselines all --samples 2 --bootstrap 20 --out ${WORK}/report
                        --ablations ${WORK}/a.lsm ${WORK}/novq.lsm ${WORK}/a2.lsm
                        --save-predictions
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "eval failed (${rc}): ${out} ${err}")
endif()
foreach(f table1.md table1.csv report.json tlcc.png tlcc.svg table2.md table2.csv)
  if(NOT EXISTS ${WORK}/report/${f})
    message(FATAL_ERROR "eval did not write ${f}")
  endif()
endforeach()
# --save-predictions: every method's outputs (each sample) in the L2L layout, paired with the
# speaker arrays of the test split, and an index.
file(READ ${WORK}/report/predictions/index.json index)
foreach(folder ours/sample_0 ours/sample_1 nn_motion/sample_0 delayed_mirror/sample_0
               ours_random_walk/sample_1 planted_policy/sample_1 a_bundle_1/sample_0 a_bundle_2/sample_1)
  foreach(f p0_list_faces_clean_deca.npy p1_speak_faces_clean_deca.npy
            p1_speak_audio_clean_deca.npy)
    set(path ${WORK}/report/predictions/${folder}/test/${f})
    if(NOT EXISTS ${path})
      message(FATAL_ERROR "--save-predictions did not write ${path}")
    endif()
  endforeach()
  file(SIZE ${WORK}/report/predictions/${folder}/test/p0_list_faces_clean_deca.npy saved)
  file(SIZE ${WORK}/corpus/test/p0_list_faces_clean_deca.npy expected)
  if(NOT saved EQUAL expected)
    message(FATAL_ERROR "${folder}: listener array of ${saved} bytes, the test split's has ${expected}")
  endif()
  string(FIND "${index}" "\"folder\": \"${folder}\"" pos)
  if(pos LESS 0)
    message(FATAL_ERROR "index.json does not list ${folder}:\n${index}")
  endif()
endforeach()
file(READ ${WORK}/report/table1.md t1)
foreach(row "| *GT* " "| NN motion " "| NN audio " "| Random " "| Median " "| Mirror "
            "| Delayed Mirror " "| Random Expression " "| Ours Random Walk "
            "| Planted policy " "| Ours ")
  string(FIND "${t1}" "${row}" pos)
  if(pos LESS 0)
    message(FATAL_ERROR "Table 1 lacks the row '${row}':\n${t1}")
  endif()
endforeach()
file(READ ${WORK}/report/table2.md t2)
foreach(row "| a " "| NoVQ a+m " "| Full " "seeds per row: a 2, NoVQ a+m 1, Full 1"
            "### Spread over training seeds")
  string(FIND "${t2}" "${row}" pos)
  if(pos LESS 0)
    message(FATAL_ERROR "Table 2 lacks '${row}':\n${t2}")
  endif()
endforeach()
# Per cue (--conversations): the a bundles as a variant of two seeds beside Full.
execute_process(COMMAND ${CLI} eval --conversations ${WORK}/corpus/conversations/test
                        --model ${MODEL} --ablations ${WORK}/a.lsm ${WORK}/a2.lsm
                        --baselines none -n 1 --bootstrap 0 --out ${WORK}/cues --quiet
                RESULT_VARIABLE cue_rc ERROR_VARIABLE cue_err OUTPUT_QUIET)
if(NOT cue_rc EQUAL 0)
  message(FATAL_ERROR "eval --conversations --ablations failed (${cue_rc}): ${cue_err}")
endif()
file(READ ${WORK}/cues/cues.md cues)
foreach(needle "## Table 2 per cue" "a: a bundle 1 a bundle 2; Full: Ours" "| a | 2 |"
               "| Full | 1 |" "| Planted policy |")
  string(FIND "${cues}" "${needle}" pos)
  if(pos LESS 0)
    message(FATAL_ERROR "cues.md lacks '${needle}':\n${cues}")
  endif()
endforeach()
# The same bundle twice is refused (each bundle of a row counts as one seed).
execute_process(COMMAND ${CLI} eval --model ${MODEL} --data ${WORK}/corpus --baselines none
                        --ablations ${WORK}/a.lsm ${WORK}/a.lsm --out ${WORK}/twice
                RESULT_VARIABLE twice_rc ERROR_VARIABLE twice_err OUTPUT_QUIET)
if(twice_rc EQUAL 0 OR NOT twice_err MATCHES "a.lsm: given twice")
  message(FATAL_ERROR "a bundle given twice was not refused (${twice_rc}): ${twice_err}")
endif()
string(FIND "${out}" "run time: total" pos)
if(pos LESS 0)
  message(FATAL_ERROR "no run-time summary:\n${out}")
endif()
string(FIND "${err}" "Ours" pos)
if(pos LESS 0)
  message(FATAL_ERROR "no progress lines on stderr:\n${err}")
endif()
# `evaluate` is an alias; a bad baseline name is refused with a message.
execute_process(COMMAND ${CLI} evaluate --model ${MODEL} --data ${WORK}/corpus --baselines telepathy
                        --out ${WORK}/bad
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "unknown baseline 'telepathy'")
  message(FATAL_ERROR "a bad baseline was not refused (${rc}): ${err}")
endif()
# A broken or foreign --policy-config is refused naming the file, per cue and for Table 1.
file(WRITE ${WORK}/truncated_policy.json "{\"fps\": ")
file(WRITE ${WORK}/policy25.json "{\"fps\": 25.0}")
foreach(policy truncated_policy policy25)
  execute_process(COMMAND ${CLI} eval --conversations ${WORK}/corpus/conversations/test
                          --baselines none --policy-config ${WORK}/${policy}.json
                          --bootstrap 0 --out ${WORK}/bad_policy_cues
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "${policy}.json")
    message(FATAL_ERROR "per cue: --policy-config ${policy}.json was not refused (${rc}): ${err}")
  endif()
  execute_process(COMMAND ${CLI} eval --model ${MODEL} --data ${WORK}/corpus --baselines none
                          --policy-config ${WORK}/${policy}.json --bootstrap 0
                          --out ${WORK}/bad_policy_t1
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(rc EQUAL 0 OR NOT err MATCHES "${policy}.json")
    message(FATAL_ERROR "Table 1: --policy-config ${policy}.json was not refused (${rc}): ${err}")
  endif()
endforeach()
# Table 1 with options that replace the bundle's sampling (--temperature / --top-p / --guidance
# / --clip-edges apply to Ours and the ablations, not only per cue): the report says which, and
# Ours' outputs change.
function(expect_table1_override name title)
  execute_process(COMMAND ${CLI} eval --model ${MODEL} --data ${WORK}/corpus --split test
                          --baselines none --bootstrap 0 ${ARGN}
                          --save-predictions --out ${WORK}/${name} --quiet
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "eval ${ARGN} failed (${rc}): ${err}")
  endif()
  file(READ ${WORK}/${name}/table1.md t1)
  if(NOT t1 MATCHES "${title}")
    message(FATAL_ERROR "Table 1 does not say '${title}':\n${t1}")
  endif()
  set(p predictions/ours/sample_0/test/p0_list_faces_clean_deca.npy)
  file(SHA256 ${WORK}/${name}/${p} changed_h)
  file(SHA256 ${WORK}/report/${p} default_h)
  if(changed_h STREQUAL default_h)
    message(FATAL_ERROR "Ours' outputs did not change with ${ARGN}")
  endif()
endfunction()
expect_table1_override(sampled "Ours sampled at temperature 0.5, top-p 0.9, guidance 1"
                       --temperature 0.5 --guidance 1)
file(READ ${WORK}/sampled/report.json report)
string(JSON sampled_t GET "${report}" info sampling temperature)
if(NOT sampled_t EQUAL 0.5)
  message(FATAL_ERROR "report.json info.sampling.temperature is '${sampled_t}'")
endif()
# --clip-edges mean: the sessions 1-22 rule (docs/model.md, "Clip edges").
expect_table1_override(mean_edges "Ours generated with mean clip edges" --clip-edges mean)
# The face's sampling options are for factored codes: Ours with one codebook is refused, named.
execute_process(COMMAND ${CLI} eval --model ${MODEL} --data ${WORK}/corpus --baselines none
                        --face-temperature-scale 1.2 --out ${WORK}/badface
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "has one codebook")
  message(FATAL_ERROR "--face-temperature-scale on a one-codebook model was not refused (${rc}): ${err}")
endif()
# A guidance scale an ablation bundle was not trained for is refused, naming it, before any work.
execute_process(COMMAND ${CLI} eval --model ${MODEL} --data ${WORK}/corpus --baselines none
                        --ablations ${WORK}/a.lsm --guidance 2 --out ${WORK}/badguidance
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(rc EQUAL 0 OR NOT err MATCHES "a.lsm: guidance 2.0+ needs a token predictor")
  message(FATAL_ERROR "a guidance the ablation cannot take was not refused (${rc}): ${err}")
endif()
