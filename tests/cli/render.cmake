# cmake -DCLI=<listener-cli> -DWORK=<dir> -P render.cmake   (needs an X display: Xvfb)
# listener-cli render end to end: a short synthetic FLAME JSON motion rendered alone, beside a
# speaker video (whose audio is muxed) and with explicit audio; each output is checked with
# `listener-cli info` and, where available, ffprobe's exact frame count.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

# 36 frames at 30 fps (1.2 s): the mouth opens and closes, the head nods and turns.
set(expression "")
set(jaw "")
set(orient "")
foreach(i RANGE 35)
  math(EXPR m "${i} % 10")
  math(EXPR n "(${i} / 3) % 10")
  set(row "0.${m}, 0.${n}")
  foreach(k RANGE 2 49)
    string(APPEND row ", 0")
  endforeach()
  if(i GREATER 0)
    string(APPEND expression ",")
    string(APPEND jaw ",")
    string(APPEND orient ",")
  endif()
  string(APPEND expression "[${row}]")
  string(APPEND jaw "[0.0${m}, 0, 0]")
  string(APPEND orient "[0.${n}, -0.0${m}, 0]")
endforeach()
file(WRITE ${WORK}/motion.json "{\"format\": \"listener-studio/flame-sequence\", \"version\": 1, \"fps\": 30, \"frames\": 36,
 \"expression\": [${expression}], \"jaw_pose\": [${jaw}], \"global_orient\": [${orient}]}\n")

find_program(FFMPEG ffmpeg)
find_program(FFPROBE ffprobe)

function(run_render)
  execute_process(COMMAND ${CLI} render ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "render ${ARGN} failed (${rc}): ${out} ${err}")
  endif()
  string(FIND "${err}" "frames/s" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "render printed no progress with frames/s: ${err}")
  endif()
  message(STATUS "${out}")
endfunction()

# info must say: h264, the size, the frame count; `audio` decides whether an audio line is expected.
function(check_video file size frames audio)
  execute_process(COMMAND ${CLI} info ${file} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "info ${file}: ${err}")
  endif()
  string(FIND "${out}" "video: h264 ${size} at" at)
  string(FIND "${out}" "~${frames} frames" at2)
  string(FIND "${out}" "audio: aac" at3)
  if(at EQUAL -1 OR at2 EQUAL -1)
    message(FATAL_ERROR "info ${file}: expected h264 ${size}, ${frames} frames: ${out}")
  endif()
  if(audio AND at3 EQUAL -1)
    message(FATAL_ERROR "info ${file}: expected an AAC audio track: ${out}")
  endif()
  if(NOT audio AND NOT at3 EQUAL -1)
    message(FATAL_ERROR "info ${file}: expected no audio: ${out}")
  endif()
  if(FFPROBE)
    execute_process(COMMAND ${FFPROBE} -v error -count_frames -select_streams v:0
                            -show_entries stream=nb_read_frames -of csv=p=0 ${file}
                    OUTPUT_VARIABLE counted OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT counted EQUAL frames)
      message(FATAL_ERROR "${file}: ffprobe decodes ${counted} frames, expected ${frames}")
    endif()
  endif()
endfunction()

# 1. The listener alone.
run_render(--motion ${WORK}/motion.json --size 256x192 --out ${WORK}/alone.mp4)
check_video(${WORK}/alone.mp4 256x192 36 FALSE)
# At another frame rate: 1.2 s at 15 fps.
run_render(--motion ${WORK}/motion.json --size 128x128 --fps 15 --out ${WORK}/fps15.mp4)
check_video(${WORK}/fps15.mp4 128x128 18 FALSE)

if(FFMPEG)
  # 2. Beside a 320x240, 25 fps speaker video with a tone: a 342-wide panel (256 * 4/3 = 341.3,
  # rounded up to even) next to the 256x256 render; the speaker's audio is muxed.
  execute_process(COMMAND ${FFMPEG} -nostdin -v error -y -f lavfi -i testsrc=size=320x240:rate=25
                          -f lavfi -i sine=frequency=330:sample_rate=44100 -t 2 -c:v libx264
                          -pix_fmt yuv420p -c:a aac ${WORK}/speaker.mp4 RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "could not make the speaker fixture")
  endif()
  run_render(--motion ${WORK}/motion.json --speaker-video ${WORK}/speaker.mp4 --size 256x256
             --out ${WORK}/side.mp4)
  check_video(${WORK}/side.mp4 598x256 36 TRUE)
  # --no-audio drops it.
  run_render(--motion ${WORK}/motion.json --speaker-video ${WORK}/speaker.mp4 --size 256x256
             --no-audio --out ${WORK}/side-silent.mp4)
  check_video(${WORK}/side-silent.mp4 598x256 36 FALSE)
  # 3. Explicit audio, longer than the motion: trimmed to 1.2 s.
  execute_process(COMMAND ${FFMPEG} -nostdin -v error -y -f lavfi -i sine=frequency=440:sample_rate=16000
                          -t 3 ${WORK}/voice.wav RESULT_VARIABLE rc)
  run_render(--motion ${WORK}/motion.json --audio ${WORK}/voice.wav --size 128x128 --out ${WORK}/voice.mp4)
  check_video(${WORK}/voice.mp4 128x128 36 TRUE)
  if(FFPROBE)
    execute_process(COMMAND ${FFPROBE} -v error -select_streams a:0 -show_entries stream=duration
                            -of csv=p=0 ${WORK}/voice.mp4
                    OUTPUT_VARIABLE seconds OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT seconds MATCHES "^1\\.2")
      message(FATAL_ERROR "voice.mp4: audio lasts ${seconds} s, expected 1.2")
    endif()
  endif()
endif()

# Ctrl-C (SIGINT) mid-render: exit 130, nothing at the output path, no partial file.
find_program(TIMEOUT timeout)
if(TIMEOUT)
  set(zeros "")
  foreach(k RANGE 2 49)
    string(APPEND zeros ", 0")
  endforeach()
  set(expression "[0.1, 0${zeros}]")
  set(jaw "[0.01, 0, 0]")
  set(orient "[0.05, 0, 0]")
  foreach(i RANGE 1 899)
    string(APPEND expression ",[0.${i}, 0${zeros}]")
    string(APPEND jaw ",[0.01, 0, 0]")
    string(APPEND orient ",[0.05, 0.0${i}, 0]")
  endforeach()
  file(WRITE ${WORK}/long.json "{\"version\": 1, \"fps\": 30, \"frames\": 900, \"expression\": [${expression}],
 \"jaw_pose\": [${jaw}], \"global_orient\": [${orient}]}\n")
  execute_process(COMMAND ${TIMEOUT} -s INT 4 ${CLI} render --motion ${WORK}/long.json --size 256x256
                          --out ${WORK}/cancelled.mp4 RESULT_VARIABLE rc ERROR_VARIABLE err)
  string(FIND "${err}" "cancelled after" at)
  if(at EQUAL -1 OR EXISTS ${WORK}/cancelled.mp4)
    message(FATAL_ERROR "Ctrl-C during render: rc ${rc}, ${err}")
  endif()
endif()

# Errors name the file; no partial files are left behind.
execute_process(COMMAND ${CLI} render --motion ${WORK}/motion.json --face ${WORK}/nope.npz --out ${WORK}/x.mp4
                RESULT_VARIABLE rc ERROR_VARIABLE err)
string(FIND "${err}" "nope.npz" at)
if(rc EQUAL 0 OR at EQUAL -1)
  message(FATAL_ERROR "render with a missing face file: rc ${rc}, ${err}")
endif()
file(WRITE ${WORK}/broken.json "{\"version\": 1, \"fps\": 30, \"frames\": 3}")
execute_process(COMMAND ${CLI} render --motion ${WORK}/broken.json --out ${WORK}/x.mp4
                RESULT_VARIABLE rc ERROR_VARIABLE err)
string(FIND "${err}" "broken.json" at)
if(rc EQUAL 0 OR at EQUAL -1)
  message(FATAL_ERROR "render with a broken motion file: rc ${rc}, ${err}")
endif()
execute_process(COMMAND ${CLI} render --motion ${WORK}/motion.json --size 12xfoo --out ${WORK}/x.mp4
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "render with a bad --size: rc ${rc}, ${err}")
endif()
if(EXISTS ${WORK}/x.mp4)
  message(FATAL_ERROR "a failed render left ${WORK}/x.mp4")
endif()
file(GLOB partials ${WORK}/*.partial-*)
if(partials)
  message(FATAL_ERROR "partial files left: ${partials}")
endif()
message(STATUS "cli render checks passed")
