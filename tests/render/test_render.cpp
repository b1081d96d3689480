// render/: a 7-positioner scene drawn offscreen; colours read back from the pixels; the video
// decoded again; the HTML report opened in headless Chromium.
#include <sys/wait.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include <gtest/gtest.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
}

#include "models/envelope.h"
#include "models/error.h"
#include "render/movie.h"
#include "render/renderer.h"
#include "render/report.h"
#include "scenes/generate.h"
#include "tests/testing/helpers.h"

namespace fibertwin::render {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Positioner 1 (index 0) moves to its target and converges; positioner 2 (index 1) has a
// target but never moves (deadlocked at the end); the others have no target and hold.
struct SevenScene {
  Scene scene;
  Trajectory trajectory;
  JointPose converged_pose{120 * kDeg, 150 * kDeg};

  SevenScene() {
    Model model = load_model("moons");
    Layout layout = hex_layout(7, model.pitch_mm);
    TargetSet targets;
    const Arm arm0 = make_arm(model, layout.positioners[0].base, 0);
    const Arm arm1 = make_arm(model, layout.positioners[1].base, 0);
    targets.origin = "hand-made";
    targets.targets.push_back(
        {layout.positioners[0].id, fiber_position(arm0, converged_pose), Parity::kR, 0, 1});
    targets.targets.push_back(
        {layout.positioners[1].id, fiber_position(arm1, {0.0, 150 * kDeg}), Parity::kR, 0, 2});
    scene = make_scene(std::move(model), std::move(layout), std::move(targets), "seven");
    // Samples at 0, 1, 2 s: positioner 1 arrives at t = 1 and holds.
    trajectory.times = {0, 1, 2};
    trajectory.positioners = scene.arms.size();
    for (size_t k = 0; k < 3; ++k)
      for (size_t i = 0; i < scene.arms.size(); ++i) {
        JointPose p = scene.start[i];
        if (i == 0 && k > 0) p = converged_pose;
        trajectory.alpha.push_back(p.alpha);
        trajectory.beta.push_back(p.beta);
      }
  }
};

ViewOptions top_view(int w = 400, int h = 400) {
  ViewOptions v;
  v.width = w;
  v.height = h;
  v.overlay = false;  // nothing over the positioners whose pixels are read
  return v;
}

void expect_colour_near(const Rgb& got, const Rgb& want, int tolerance, const std::string& what) {
  EXPECT_LE(std::abs(got.r - want.r), tolerance)
      << what << ": r " << int(got.r) << " vs " << int(want.r);
  EXPECT_LE(std::abs(got.g - want.g), tolerance)
      << what << ": g " << int(got.g) << " vs " << int(want.g);
  EXPECT_LE(std::abs(got.b - want.b), tolerance)
      << what << ": b " << int(got.b) << " vs " << int(want.b);
}

Rgb pixel_at(const Renderer& r, const Image& image, Vec2 p, double z) {
  double column = 0, row = 0;
  r.project(p.x(), p.y(), z, column, row);
  const int x = static_cast<int>(std::floor(column)), y = static_cast<int>(std::floor(row));
  EXPECT_TRUE(x >= 0 && y >= 0 && x < image.width && y < image.height) << "point outside the frame";
  return image.at(std::clamp(x, 0, image.width - 1), std::clamp(y, 0, image.height - 1));
}

TEST(Render, FrameIsNotBlank) {
  const SevenScene s;
  Renderer renderer(s.scene, top_view());
  const Image image = renderer.render(snapshot_at(s.scene, s.trajectory, 0));
  ASSERT_EQ(image.width, 400);
  ASSERT_EQ(image.height, 400);
  size_t drawn = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) drawn += !(image.at(x, y) == background_colour());
  EXPECT_GT(drawn, static_cast<size_t>(image.width * image.height / 20)) << "almost nothing drawn";
  EXPECT_LT(drawn, static_cast<size_t>(image.width * image.height)) << "no background left";
}

TEST(Render, PixelUnderAFiberHasTheFiberColour) {
  const SevenScene s;
  Renderer renderer(s.scene, top_view());
  const Snapshot snap = snapshot_at(s.scene, s.trajectory, 2);
  const Image image = renderer.render(snap);
  const Vec2 fiber = fiber_position(s.scene.arms[3], snap.poses[3]);
  expect_colour_near(pixel_at(renderer, image, fiber, 20), fiber_colour(), 12,
                     "fiber of positioner 4");
}

TEST(Render, AFixedObstacleIsAPostOfItsOwnColourAndNoArm) {
  // Two positioners and a 2 mm disc between them, clear of both folded arms.
  Model model = load_model("moons");
  Layout layout = hex_layout(2, model.pitch_mm);
  LayoutEntry disc;
  disc.id = 900;
  disc.base = 0.5 * (layout.positioners[0].base + layout.positioners[1].base) + Vec2(0, 14);
  disc.enabled = false;
  disc.obstacle_radius = 2.0;
  layout.positioners.push_back(disc);
  const Scene scene = make_scene(std::move(model), std::move(layout), TargetSet{}, "disc");
  Trajectory tr;
  tr.times = {0};
  tr.positioners = 3;
  for (const JointPose& p : scene.start) {
    tr.alpha.push_back(p.alpha);
    tr.beta.push_back(p.beta);
  }
  Renderer renderer(scene, top_view());
  const Image image = renderer.render(snapshot_at(scene, tr, 0));
  expect_colour_near(pixel_at(renderer, image, scene.arms[2].base, 20), obstacle_colour(), 12,
                     "the disc's centre");
  // Just outside its radius: no base disc or arm drawn for it.
  expect_colour_near(pixel_at(renderer, image, scene.arms[2].base + Vec2(0, 3.0), 20),
                     background_colour(), 12, "beside the disc");
}

TEST(Render, ConvergedAndDeadlockedPositionersGetTheirColours) {
  const SevenScene s;
  const Snapshot snap = snapshot_at(s.scene, s.trajectory, 2);
  ASSERT_EQ(snap.status[0], Status::kConverged);
  ASSERT_EQ(snap.status[1], Status::kDeadlocked);
  EXPECT_EQ(snap.status[2], Status::kIdle);
  EXPECT_EQ(snap.converged, 1);
  EXPECT_EQ(snap.moving, 0);
  // Half-way in time positioner 1 is moving and positioner 2 is stalled.
  const Snapshot mid = snapshot_at(s.scene, s.trajectory, 0.5);
  EXPECT_EQ(mid.status[0], Status::kMoving);
  EXPECT_EQ(mid.status[1], Status::kStalled);

  Renderer renderer(s.scene, top_view());
  const Image image = renderer.render(snap);
  const EnvelopeLayer* upper = &s.scene.model.layers[0];
  for (const EnvelopeLayer& l : s.scene.model.layers)
    if (l.z_max_mm > upper->z_max_mm) upper = &l;
  // A point on the upper capsule's axis, away from the fiber dot at its end.
  for (size_t i : {size_t{0}, size_t{1}}) {
    const Capsule c = layer_capsule(s.scene.arms[i], *upper, snap.poses[i]);
    const Vec2 p = c.a + 0.25 * (c.b - c.a);
    expect_colour_near(pixel_at(renderer, image, p, upper->z_max_mm), status_colour(snap.status[i]),
                       6, "upper capsule of index " + std::to_string(i));
  }
}

TEST(Render, PerspectiveViewDrawsTheScene) {
  const SevenScene s;
  ViewOptions v = top_view(320, 240);
  v.kind = ViewKind::kPerspective;
  Renderer renderer(s.scene, v);
  const Image image = renderer.render(snapshot_at(s.scene, s.trajectory, 1));
  size_t drawn = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) drawn += !(image.at(x, y) == background_colour());
  EXPECT_GT(drawn, static_cast<size_t>(image.width * image.height / 50));
}

TEST(Render, TheBodiesAreDrawnInThePerspectiveViewInTheUnitsColours) {
  const SevenScene s;
  ViewOptions v = top_view(320, 240);
  v.kind = ViewKind::kPerspective;
  Renderer envelope(s.scene, v);
  const Image capsules = envelope.render(snapshot_at(s.scene, s.trajectory, 1));
  v.bodies = true;
  Renderer renderer(s.scene, v);
  const Image bodies = renderer.render(snapshot_at(s.scene, s.trajectory, 1));
  size_t drawn = 0, differ = 0;
  for (int y = 0; y < bodies.height; ++y)
    for (int x = 0; x < bodies.width; ++x) {
      drawn += !(bodies.at(x, y) == background_colour());
      differ += !(bodies.at(x, y) == capsules.at(x, y));
    }
  EXPECT_GT(drawn, static_cast<size_t>(bodies.width * bodies.height / 50));
  EXPECT_GT(differ, static_cast<size_t>(bodies.width * bodies.height / 100));
  // The top of unit 1's fiber holder (converged: green), 15 mm along its beta arm, 11 mm high:
  // lit, so a shade of the state's colour, green above red and blue.
  const Arm& arm = s.scene.arms[0];
  const JointPose q = s.converged_pose;
  const Vec2 elbow = elbow_position(arm, q.alpha);
  const double phi = arm.orient + q.alpha + q.beta;
  const Rgb top =
      pixel_at(renderer, bodies, elbow + 15.0 * Vec2(std::cos(phi), std::sin(phi)), 11.0);
  EXPECT_GT(top.g, top.r) << int(top.r) << "," << int(top.g) << "," << int(top.b);
  EXPECT_GT(top.g, top.b) << int(top.r) << "," << int(top.g) << "," << int(top.b);
  // Only in perspective, and only for a model that states them.
  FIBERTWIN_EXPECT_THROWS_MESSAGE(Renderer(s.scene,
                                           [] {
                                             ViewOptions t = top_view();
                                             t.bodies = true;
                                             return t;
                                           }()),
                                  InputError, "perspective view");
}

TEST(Render, RenderingLeavesTheTrajectoryUnchanged) {
  const SevenScene s;
  const Trajectory before = s.trajectory;
  MovieOptions m;
  m.view = top_view(64, 64);
  m.still = fibertwin::testing::temp_dir() + "/still.png";
  render_movie(s.scene, s.trajectory, m);
  EXPECT_EQ(before.alpha, s.trajectory.alpha);
  EXPECT_EQ(before.beta, s.trajectory.beta);
  EXPECT_EQ(before.times, s.trajectory.times);
  const Image still = read_png(m.still);
  EXPECT_EQ(still.width, 64);
}

TEST(Render, PngFramesOnePerSampleOrAtTheFrameRate) {
  const SevenScene s;
  MovieOptions m;
  m.view = top_view(64, 48);
  m.png_dir = fibertwin::testing::temp_dir() + "/frames";
  EXPECT_EQ(render_movie(s.scene, s.trajectory, m).frames, 3u);
  EXPECT_TRUE(std::filesystem::exists(m.png_dir + "/frame_00002.png"));
  m.fps = 4;
  m.png_dir += "4";
  EXPECT_EQ(render_movie(s.scene, s.trajectory, m).frames, 9u);  // 0, 0.25, ..., 2
  EXPECT_EQ(read_png(m.png_dir + "/frame_00008.png").height, 48);
}

// Decodes every frame of the first video stream; returns the count and the size.
int decoded_frames(const std::string& path, int& width, int& height) {
  AVFormatContext* format = nullptr;
  if (avformat_open_input(&format, path.c_str(), nullptr, nullptr) < 0) return -1;
  avformat_find_stream_info(format, nullptr);
  const int stream = av_find_best_stream(format, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (stream < 0) return -2;
  const AVCodecParameters* par = format->streams[stream]->codecpar;
  width = par->width;
  height = par->height;
  const AVCodec* codec = avcodec_find_decoder(par->codec_id);
  AVCodecContext* decoder = avcodec_alloc_context3(codec);
  avcodec_parameters_to_context(decoder, par);
  if (avcodec_open2(decoder, codec, nullptr) < 0) return -3;
  AVPacket* packet = av_packet_alloc();
  AVFrame* frame = av_frame_alloc();
  int count = 0;
  auto drain = [&] {
    while (avcodec_receive_frame(decoder, frame) >= 0) ++count;
  };
  while (av_read_frame(format, packet) >= 0) {
    if (packet->stream_index == stream && avcodec_send_packet(decoder, packet) >= 0) drain();
    av_packet_unref(packet);
  }
  avcodec_send_packet(decoder, nullptr);
  drain();
  av_frame_free(&frame);
  av_packet_free(&packet);
  avcodec_free_context(&decoder);
  avformat_close_input(&format);
  return count;
}

TEST(Render, Mp4DecodesToTheExpectedFramesAndSize) {
  const SevenScene s;
  MovieOptions m;
  m.view = top_view(160, 120);
  m.fps = 10;  // 0, 0.1, ..., 2.0 s: 21 frames
  m.mp4 = fibertwin::testing::temp_dir() + "/move.mp4";
  const MovieStats stats = render_movie(s.scene, s.trajectory, m);
  EXPECT_EQ(stats.frames, 21u);
  int w = 0, h = 0;
  EXPECT_EQ(decoded_frames(m.mp4, w, h), 21);
  EXPECT_EQ(w, 160);
  EXPECT_EQ(h, 120);
  // Nothing but the video is left in the directory (the temporary file was renamed).
  size_t files = 0;
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(m.mp4).parent_path()))
    files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

TEST(Render, OddVideoSizeIsAnInputError) {
  const SevenScene s;
  MovieOptions m;
  m.view = top_view(161, 120);
  m.mp4 = fibertwin::testing::temp_dir() + "/odd.mp4";
  FIBERTWIN_EXPECT_THROWS_MESSAGE(render_movie(s.scene, s.trajectory, m), InputError, "even");
}

TEST(Render, ContactsAreReadTolerantlyAndColoured) {
  const SevenScene s;
  const std::string path = fibertwin::testing::temp_dir() + "/twin.json";
  fibertwin::testing::write_text(path, R"({"contacts": [
      {"t_s": 1.0, "ids": [3, 4], "layer": "upper", "depth_mm": 0.1},
      {"id_a": 5, "id_b": 6, "layer": "lower", "first_s": 0.9, "last_s": 1.3, "t_s": 1.2},
      {"note": "no time, skipped", "ids": [7]},
      "not an object"], "other": 1})");
  const std::vector<Contact> contacts = read_contacts(path);
  ASSERT_EQ(contacts.size(), 2u);
  EXPECT_EQ(contacts[1].ids, (std::vector<int>{5, 6}));
  EXPECT_EQ(contacts[1].deepest_s, 1.2);  // the twin's deepest instant, beside its interval
  EXPECT_EQ(contacts[1].layer, "lower");
  EXPECT_EQ(contacts[0].deepest_s, -1.0);  // an instant alone is the interval, not a deepest
  const Snapshot snap = snapshot_at(s.scene, s.trajectory, 1.0, contacts, 0.1);
  EXPECT_EQ(snap.status[2], Status::kContact);  // ids 3 and 4 are indices 2 and 3
  EXPECT_EQ(snap.status[3], Status::kContact);
  EXPECT_EQ(snap.status[4], Status::kContact);  // the episode 0.9 .. 1.3 s holds t = 1
  EXPECT_EQ(snap.status[6], Status::kIdle);
  const Snapshot later = snapshot_at(s.scene, s.trajectory, 1.6, contacts, 0.1);
  EXPECT_EQ(later.status[4], Status::kIdle);
}

TEST(Render, OneStillPerContactZoomedOnThePairAtItsDeepestInstant) {
  const SevenScene s;
  const std::string dir = fibertwin::testing::temp_dir() + "/stills";
  std::vector<Contact> contacts(3);
  contacts[0].ids = {1, 2};
  contacts[0].first_s = 0.5;
  contacts[0].last_s = 1.5;
  contacts[0].deepest_s = 1.0;
  contacts[0].layer = "upper";
  contacts[1].ids = {3, 99};  // 99 is not in the scene: framed on 3 alone
  contacts[1].first_s = 2.0;
  contacts[1].last_s = 2.0;
  contacts[2].ids = {98};  // nobody known: no still
  ViewOptions v = top_view(200, 200);
  v.overlay = false;
  const std::vector<std::string> files =
      write_contact_stills(s.scene, s.trajectory, contacts, v, dir);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(std::filesystem::path(files[0]).filename(), "contact_001_1_2_upper.png");
  EXPECT_EQ(std::filesystem::path(files[1]).filename(), "contact_002_3_99.png");
  // The same pixels as the pair's neighbourhood drawn by hand at the deepest instant, both ringed
  // and in contact colour.
  ViewOptions zoom = v;
  zoom.has_region = true;
  const Vec2 mid = 0.5 * (s.scene.arms[0].base + s.scene.arms[1].base);
  zoom.region_x_mm = mid.x();
  zoom.region_y_mm = mid.y();
  zoom.region_r_mm = 1.6 * std::max(s.scene.model.pitch_mm, s.scene.model.reach_mm());
  zoom.highlight = {1, 2};
  Renderer expected(s.scene, zoom);
  const Image want = expected.render(
      snapshot_at(s.scene, s.trajectory, 1.0, contacts, contact_window(s.trajectory, 0)));
  const Image got = read_png(files[0]);
  ASSERT_EQ(got.width, 200);
  ASSERT_EQ(got.height, 200);
  EXPECT_TRUE(got.rgb == want.rgb);
  // At most max_stills.
  EXPECT_EQ(write_contact_stills(s.scene, s.trajectory, contacts, v, dir + "/one", 1).size(), 1u);
}

std::string plan_report_json() {
  return R"({"positioners": 7, "targets": 2, "converged": 1, "makespan_s": 2.0, "lower_bound_s": 1.0,
    "min_clearance_mm": {"upper": 1.5, "lower": 2.5}, "deadlocked": [{"id": 2, "error_mm": 12.5}],
    "converged_vs_time": [[0, 0], [1, 1], [2, 1]], "scene": "seven"})";
}

TEST(Render, HtmlReportIsSelfContained) {
  const SevenScene s;
  const std::string dir = fibertwin::testing::temp_dir();
  fibertwin::testing::write_text(dir + "/plan.json", plan_report_json());
  ReportOptions o;
  o.plan_report = dir + "/plan.json";
  o.video_width = 160;
  o.video_height = 120;
  o.video_fps = 5;
  const std::string html = html_report(s.scene, s.trajectory, o);
  EXPECT_NE(html.find("id=\"converged-vs-time\""), std::string::npos);
  EXPECT_NE(html.find("id=\"clearance-histogram\""), std::string::npos);
  EXPECT_NE(html.find("src=\"data:video/mp4;base64,"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos)
      << "no still of the deadlocked positioner";
  EXPECT_NE(html.find("positioner 2, 12.500 mm"), std::string::npos);
  EXPECT_EQ(html.find("http://"), html.find("http://www.w3.org/2000/svg"))
      << "an external resource";
  EXPECT_EQ(html.find("https://"), std::string::npos) << "an external resource";
  EXPECT_EQ(html.find("nan"), std::string::npos);
}

// Runs a shell command; returns its exit status, stdout in `out`.
int run(const std::string& command, std::string& out) {
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return -1;
  char buffer[65536];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) out.append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Render, HtmlReportLoadsInHeadlessChromium) {
  if (!std::filesystem::exists("/usr/bin/chromium"))
    GTEST_SKIP() << "/usr/bin/chromium is not installed";
  const SevenScene s;
  const std::string dir = fibertwin::testing::temp_dir();
  fibertwin::testing::write_text(dir + "/plan.json", plan_report_json());
  ReportOptions o;
  o.plan_report = dir + "/plan.json";
  o.video_width = 160;
  o.video_height = 120;
  o.video_fps = 5;
  fibertwin::testing::write_text(dir + "/run.html", html_report(s.scene, s.trajectory, o));
  const std::string chromium =
      "/usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic "
      "--no-first-run --disable-background-networking --disable-component-update "
      "--disable-sync --user-data-dir=" +
      dir + "/profile --virtual-time-budget=10000 ";
  std::string dom;
  ASSERT_EQ(
      run(chromium + "--dump-dom file://" + dir + "/run.html 2>" + dir + "/chromium.log", dom), 0)
      << fibertwin::testing::read_text(dir + "/chromium.log");
  EXPECT_NE(dom.find("</html>"), std::string::npos) << "the page did not load";
  EXPECT_NE(dom.find("id=\"converged-vs-time\""), std::string::npos) << "no plot in the DOM";
  EXPECT_NE(dom.find("<polyline"), std::string::npos) << "the plot has no curve";
  EXPECT_NE(dom.find("<video"), std::string::npos) << "no video element";
  EXPECT_NE(dom.find("src=\"data:video/mp4;base64,"), std::string::npos)
      << "the video has no data source";
  // The page's script marks the body once the browser has decoded the first video frame.
  EXPECT_NE(dom.find("data-video=\"loaded\""), std::string::npos)
      << "the browser did not decode the video";
  // A screenshot of the page is not blank.
  std::string ignored;
  ASSERT_EQ(run(chromium + "--window-size=900,1200 --screenshot=" + dir + "/shot.png file://" +
                    dir + "/run.html 2>>" + dir + "/chromium.log",
                ignored),
            0);
  const Image shot = read_png(dir + "/shot.png");
  size_t non_white = 0;
  for (int y = 0; y < shot.height; ++y)
    for (int x = 0; x < shot.width; ++x) non_white += !(shot.at(x, y) == Rgb{255, 255, 255});
  EXPECT_GT(non_white, static_cast<size_t>(shot.width * shot.height / 100));
}

}  // namespace
}  // namespace fibertwin::render

namespace fibertwin::render {
namespace {

// The commands end to end: plan a small field, render it, report it.
TEST(RenderCommand, RenderAndReportWriteTheirFiles) {
  using fibertwin::testing::run_fibertwin;
  const std::string dir = fibertwin::testing::temp_dir();
  const std::string scene = "--hex 7 --random-targets 3 ";
  std::string out;
  ASSERT_EQ(
      run_fibertwin(
          "plan " + scene + "--quiet --out " + dir + "/t.csv --report " + dir + "/plan.json", &out),
      0)
      << out;
  ASSERT_EQ(
      run_fibertwin("render " + scene + "--traj " + dir + "/t.csv --size 128x96 --fps 2 --png " +
                        dir + "/frames --mp4 " + dir + "/v.mp4 --still " + dir +
                        "/s.png --highlight 1,2 "
                        "--region 0,0,40 --view perspective",
                    &out),
      0)
      << out;
  EXPECT_NE(out.find("video: "), std::string::npos) << out;
  EXPECT_EQ(read_png(dir + "/s.png").width, 128);
  EXPECT_TRUE(std::filesystem::exists(dir + "/frames/frame_00000.png"));
  ASSERT_EQ(run_fibertwin("report " + scene + "--traj " + dir + "/t.csv --plan-report " + dir +
                              "/plan.json --video " + dir + "/v.mp4 --out " + dir + "/run.html",
                          &out),
            0)
      << out;
  const std::string html = fibertwin::testing::read_text(dir + "/run.html");
  EXPECT_NE(html.find("<video"), std::string::npos);
  // Bad input is a usage error that says what to change.
  EXPECT_EQ(
      run_fibertwin(
          "render " + scene + "--traj " + dir + "/t.csv --size 12 --still " + dir + "/x.png", &out),
      static_cast<int>(ExitCode::kUsage));
  EXPECT_NE(out.find("WxH"), std::string::npos) << out;
  EXPECT_EQ(run_fibertwin("render " + scene + "--traj " + dir + "/t.csv", &out),
            static_cast<int>(ExitCode::kUsage));
  EXPECT_EQ(
      run_fibertwin("render " + scene + "--traj " + dir + "/t.csv --contact-stills " + dir + "/c",
                    &out),
      static_cast<int>(ExitCode::kUsage));
  EXPECT_NE(out.find("--contact-stills needs --contacts"), std::string::npos) << out;
  // With the twin's contacts: one still per contact (here a hand-written report of one).
  fibertwin::testing::write_text(dir + "/twin.json",
                                 R"({"contacts": [{"id_a": 1, "id_b": 2, "layer": "upper",
                                     "first_s": 0.1, "last_s": 0.3, "t_s": 0.2}]})");
  ASSERT_EQ(run_fibertwin("render " + scene + "--traj " + dir + "/t.csv --contacts " + dir +
                              "/twin.json --contact-stills " + dir + "/c --size 96x96",
                          &out),
            0)
      << out;
  EXPECT_NE(out.find("contact stills: 1 of 1 contacts"), std::string::npos) << out;
  EXPECT_EQ(read_png(dir + "/c/contact_001_1_2_upper.png").width, 96);
}

}  // namespace
}  // namespace fibertwin::render
