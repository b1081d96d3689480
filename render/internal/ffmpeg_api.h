// The FFmpeg functions the video writer calls, taken from the libraries when the first video is
// written (render/CMakeLists.txt says why they are not linked). Internal to render/.
#pragma once

// Private to render/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_RENDER
#error "render/internal/ is private to render/ and its tests: include a public header"
#endif

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

// Per library, the functions called; the headers above give their types only.
// clang-format off
#define FIBERTWIN_AVUTIL_FUNCTIONS(X)                                                 \
  X(av_d2q) X(av_dict_free) X(av_dict_set) X(av_frame_alloc) X(av_frame_free)         \
  X(av_frame_get_buffer) X(av_frame_make_writable) X(av_log_set_level) X(av_strerror)
#define FIBERTWIN_AVCODEC_FUNCTIONS(X)                                                   \
  X(av_packet_alloc) X(av_packet_free) X(av_packet_rescale_ts) X(avcodec_alloc_context3) \
  X(avcodec_find_encoder) X(avcodec_find_encoder_by_name) X(avcodec_free_context)        \
  X(avcodec_open2) X(avcodec_parameters_from_context) X(avcodec_receive_packet)          \
  X(avcodec_send_frame)
#define FIBERTWIN_AVFORMAT_FUNCTIONS(X)                                                   \
  X(av_interleaved_write_frame) X(av_write_trailer) X(avformat_alloc_output_context2)     \
  X(avformat_free_context) X(avformat_new_stream) X(avformat_write_header) X(avio_closep) \
  X(avio_open)
#define FIBERTWIN_SWSCALE_FUNCTIONS(X)              \
  X(sws_freeContext) X(sws_getContext) X(sws_scale)
// clang-format on

namespace fibertwin::render {

// A pointer per function, named as the function, as for GL (render/internal/gl_context.h).
#define FIBERTWIN_AV_POINTER(name) inline decltype(&::name) name = nullptr;
FIBERTWIN_AVUTIL_FUNCTIONS(FIBERTWIN_AV_POINTER)
FIBERTWIN_AVCODEC_FUNCTIONS(FIBERTWIN_AV_POINTER)
FIBERTWIN_AVFORMAT_FUNCTIONS(FIBERTWIN_AV_POINTER)
FIBERTWIN_SWSCALE_FUNCTIONS(FIBERTWIN_AV_POINTER)
#undef FIBERTWIN_AV_POINTER

}  // namespace fibertwin::render

namespace fibertwin::render::internal {

/// Opens libavutil, libavcodec, libavformat and libswscale and sets the pointers, once per
/// process; throws InputError naming the library when one is missing.
void load_ffmpeg();

}  // namespace fibertwin::render::internal
