#include "render/video.h"

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "models/error.h"
#include "render/internal/ffmpeg_api.h"

namespace fibertwin::render {

namespace {
std::string av_message(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}
}  // namespace

struct VideoWriter::Impl {
  std::string path, tmp_path, codec;
  int width = 0, height = 0;
  AVFormatContext* format = nullptr;
  AVCodecContext* encoder = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  int64_t next_pts = 0;
  bool finished = false;

  // Before any member needs freeing: a missing library throws with nothing to free.
  Impl() { internal::load_ffmpeg(); }

  void fail(const std::string& what, int code = 0) const {
    throw InputError(path, 0, what + (code ? ": " + av_message(code) : std::string()));
  }

  // Sends one frame (or the flush request, nullptr) and writes every packet that comes out.
  void encode(AVFrame* f) {
    int rc = avcodec_send_frame(encoder, f);
    if (rc < 0) fail("video encoding failed", rc);
    while ((rc = avcodec_receive_packet(encoder, packet)) >= 0) {
      av_packet_rescale_ts(packet, encoder->time_base, stream->time_base);
      packet->stream_index = stream->index;
      if ((rc = av_interleaved_write_frame(format, packet)) < 0) fail("cannot write the video", rc);
    }
    if (rc != AVERROR(EAGAIN) && rc != AVERROR_EOF) fail("video encoding failed", rc);
  }

  ~Impl() {
    sws_freeContext(sws);
    av_packet_free(&packet);
    av_frame_free(&frame);
    avcodec_free_context(&encoder);
    if (format) {
      if (format->pb) avio_closep(&format->pb);
      avformat_free_context(format);
    }
    if (!finished && !tmp_path.empty()) std::remove(tmp_path.c_str());
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps)
    : impl_(new Impl) {
  Impl& v = *impl_;
  v.path = path;
  v.width = width;
  v.height = height;
  if (width % 2 || height % 2)
    v.fail("the video size must be even, got " + std::to_string(width) + "x" +
           std::to_string(height) + ": pick an even --size");
  if (!(fps > 0 && fps <= 240))
    v.fail("the video frame rate must be in (0, 240] frames per second");
  const std::filesystem::path p(path);
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on chained operator+.
  std::string tmp_name = ".";
  tmp_name.append(p.filename().string()).append(".tmp").append(std::to_string(getpid()));
  v.tmp_path = (p.parent_path() / tmp_name).string();

  // The encoders' statistics are noise on a command's output; errors still show.
  av_log_set_level(AV_LOG_ERROR);
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) codec = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
  if (!codec) v.fail("libavcodec has neither libx264 nor mpeg4");
  v.codec = codec->name;
  int rc = avformat_alloc_output_context2(&v.format, nullptr, "mp4", v.tmp_path.c_str());
  if (rc < 0 || !v.format) v.fail("cannot set up an MP4 container", rc);
  v.stream = avformat_new_stream(v.format, nullptr);
  v.encoder = avcodec_alloc_context3(codec);
  if (!v.stream || !v.encoder) v.fail("out of memory for the video encoder");
  // A rational time base close to the frame rate (fps may be fractional, e.g. 12.5).
  const AVRational rate = av_d2q(fps, 100000);
  v.encoder->width = width;
  v.encoder->height = height;
  v.encoder->pix_fmt = AV_PIX_FMT_YUV420P;
  v.encoder->time_base = av_inv_q(rate);
  v.encoder->framerate = rate;
  v.encoder->gop_size = 50;
  if (v.format->oformat->flags & AVFMT_GLOBALHEADER)
    v.encoder->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* options = nullptr;
  if (v.codec == "libx264") {
    // Fast enough to keep up with the renderer; baseline-compatible main profile plays anywhere.
    av_dict_set(&options, "preset", "superfast", 0);
    av_dict_set(&options, "crf", "23", 0);
    av_dict_set(&options, "profile", "high", 0);
  } else {
    v.encoder->bit_rate = 4'000'000;
  }
  rc = avcodec_open2(v.encoder, codec, &options);
  av_dict_free(&options);
  if (rc < 0) v.fail("cannot open the " + v.codec + " encoder", rc);
  if ((rc = avcodec_parameters_from_context(v.stream->codecpar, v.encoder)) < 0)
    v.fail("video parameters", rc);
  v.stream->time_base = v.encoder->time_base;
  v.stream->avg_frame_rate = rate;
  if ((rc = avio_open(&v.format->pb, v.tmp_path.c_str(), AVIO_FLAG_WRITE)) < 0)
    v.fail("cannot create the file", rc);
  AVDictionary* mux = nullptr;
  // The index at the front, so that a browser can start playing an embedded video at once.
  av_dict_set(&mux, "movflags", "+faststart", 0);
  rc = avformat_write_header(v.format, &mux);
  av_dict_free(&mux);
  if (rc < 0) v.fail("cannot write the MP4 header", rc);

  v.frame = av_frame_alloc();
  v.packet = av_packet_alloc();
  if (!v.frame || !v.packet) v.fail("out of memory for the video frames");
  v.frame->format = AV_PIX_FMT_YUV420P;
  v.frame->width = width;
  v.frame->height = height;
  if ((rc = av_frame_get_buffer(v.frame, 0)) < 0) v.fail("out of memory for the video frames", rc);
  v.sws = sws_getContext(width, height, AV_PIX_FMT_RGB24, width, height, AV_PIX_FMT_YUV420P,
                         SWS_BILINEAR, nullptr, nullptr, nullptr);
  if (!v.sws) v.fail("cannot set up the RGB to YUV conversion");
}

VideoWriter::~VideoWriter() = default;

void VideoWriter::add(const Image& image) {
  Impl& v = *impl_;
  if (image.width != v.width || image.height != v.height)
    v.fail("frame of " + std::to_string(image.width) + "x" + std::to_string(image.height) +
           ", expected " + std::to_string(v.width) + "x" + std::to_string(v.height));
  int rc = av_frame_make_writable(v.frame);
  if (rc < 0) v.fail("video frame", rc);
  const uint8_t* src[1] = {image.rgb.data()};
  const int stride[1] = {3 * image.width};
  sws_scale(v.sws, src, stride, 0, image.height, v.frame->data, v.frame->linesize);
  v.frame->pts = v.next_pts++;
  v.encode(v.frame);
}

void VideoWriter::finish() {
  Impl& v = *impl_;
  if (v.finished) return;
  v.encode(nullptr);
  int rc = av_write_trailer(v.format);
  if (rc < 0) v.fail("cannot finish the MP4 file", rc);
  avio_closep(&v.format->pb);
  std::error_code ec;
  std::filesystem::rename(v.tmp_path, v.path, ec);
  if (ec) v.fail("cannot move the video into place: " + ec.message());
  v.finished = true;
}

const std::string& VideoWriter::codec_name() const {
  return impl_->codec;
}

}  // namespace fibertwin::render
