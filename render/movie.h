// Renders a whole move: PNG frames, an MP4 video and a still of the final state, in one pass
// over the frame times. Reads the trajectory, never changes it.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "render/renderer.h"
#include "render/state.h"

namespace fibertwin::render {

struct MovieOptions {
  ViewOptions view;
  double fps = 0;         ///< frames per second of move time; <= 0: one frame per sample
  double video_fps = 25;  ///< playback rate of the MP4 when fps <= 0 (otherwise fps)
  std::vector<Contact> contacts;
  std::string png_dir;  ///< when set: frame_00000.png, ... (the directory is created)
  std::string mp4;      ///< when set: the video
  std::string still;    ///< when set: a PNG of the final state
  /// Called after each frame with (frames done, frames); for display.
  std::function<void(size_t, size_t)> progress;
};

struct MovieStats {
  size_t frames = 0;
  double render_seconds = 0;  ///< wall time of the whole pass, encoding and writing included
  std::string codec;          ///< of the MP4, when written
};

/// Renders the frames that the options ask for; writes every output atomically.
MovieStats render_movie(const Scene& scene, const Trajectory& trajectory,
                        const MovieOptions& options);

/// One still per contact (at most `max_stills`, in the contacts' order), drawn with `view`'s size
/// and kind at the contact's deepest instant (else its first), zoomed on the pair with both
/// ringed, into `dir` as `contact_NNN_A_B[_LAYER].png` (created; each written atomically).
/// Returns the files written.
std::vector<std::string> write_contact_stills(const Scene& scene, const Trajectory& trajectory,
                                              const std::vector<Contact>& contacts,
                                              const ViewOptions& view, const std::string& dir,
                                              size_t max_stills = 50);

/// Half the spacing of the frames: a contact shows on the frame nearest to it.
double contact_window(const Trajectory& trajectory, double fps);

}  // namespace fibertwin::render
