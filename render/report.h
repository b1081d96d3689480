// The HTML run report: one self-contained file (no external JS, CSS or images) with the
// summary of the plan report, the converged-vs-time plot (the paper's Fig. 4), a histogram of
// the final clearances between neighbours, the deadlocked positioners each with a still of its
// neighbourhood, and the video of the move embedded as a data URI.
#pragma once

#include <string>

#include "scenes/scene.h"
#include "scenes/trajectory.h"

namespace fibertwin::render {

struct ReportOptions {
  std::string plan_report;  ///< JSON written by `fibertwin plan --report` (required)
  std::string twin_report;  ///< JSON written by the twin; optional, for contacts
  std::string video;        ///< an MP4 to embed; empty: render one
  int video_width = 960, video_height = 540;
  double video_fps = 0;  ///< as MovieOptions::fps (0: one frame per sample)
  int still_size = 360;  ///< side of each neighbourhood still, pixels
  int max_stills = 40;   ///< deadlocked positioners beyond this are listed without a still
};

/// Builds the report's HTML. Throws InputError when a report cannot be read.
std::string html_report(const Scene& scene, const Trajectory& trajectory,
                        const ReportOptions& options);

/// Standard base64 of `bytes`, for data URIs.
std::string base64(const std::string& bytes);

}  // namespace fibertwin::render
