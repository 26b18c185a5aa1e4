# Layers, bottom up; each may depend only on those listed before it (ARCHITECTURE.md).
add_subdirectory(base)
add_subdirectory(motion)
add_subdirectory(audio)
add_subdirectory(synth)
add_subdirectory(metrics)
add_subdirectory(media)
add_subdirectory(model)
add_subdirectory(session)
