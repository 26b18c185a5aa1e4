# Header only: the sizes every layer agrees on (sizes.h: motion columns, audio features per
# frame, frame rate, token window) and the token track's plain data (TokenEntry,
# SamplingParams, Take) with their equality and the resample seed rule; what the model, the
# session and the widgets share.
add_library(ls_types INTERFACE)
target_include_directories(ls_types INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(ls_types INTERFACE ls_base)
