// MP4 video from rendered frames: H.264 (libx264) in yuv420p, which every common player and
// browser opens; MPEG-4 part 2 when the libavcodec build has no libx264. Written to a temporary
// file beside the destination and renamed on finish(), so a killed run leaves no half video.
#pragma once

#include <memory>
#include <string>

#include "render/image.h"

namespace fibertwin::render {

class VideoWriter {
 public:
  /// Opens the encoder for frames of width x height (both even) at `fps` frames per second.
  /// Throws InputError naming `path` when it cannot.
  VideoWriter(const std::string& path, int width, int height, double fps);
  ~VideoWriter();  ///< without finish(): removes the temporary file
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  void add(const Image& frame);
  /// Flushes the encoder, writes the trailer and renames the file into place.
  void finish();
  /// The encoder in use ("libx264" or "mpeg4").
  const std::string& codec_name() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fibertwin::render
