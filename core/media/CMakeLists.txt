# FFmpeg stays behind this library: public headers are FFmpeg-free, FFmpeg is linked PRIVATE.
ls_add_core_library(media
  SOURCES ffmpegutil.cpp mediainfo.cpp audiodecoder.cpp videoreader.cpp videowriter.cpp imageops.cpp
  PUBLIC_LIBS ls_audio ls_base
  PRIVATE_LIBS PkgConfig::FFMPEG)
