// The CSV readers: every kind of bad input names the file, the line and the field.
#include <gtest/gtest.h>

#include <climits>

#include "models/error.h"
#include "scenes/scene.h"
#include "scenes/trajectory.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using testing::temp_dir;
using testing::write_text;

std::string file(const std::string& text) {
  const std::string path = temp_dir() + "/f.csv";
  write_text(path, text);
  return path;
}

TEST(Readers, LayoutWithCommentsAnyColumnOrderAndUnknownColumns) {
  const std::string p =
      file("# a layout\nx_mm,id,y_mm,colour\n1.5,7,2.5,red\n# end\n-3,8,4,blue\n");
  const Layout l = read_layout(p);
  ASSERT_EQ(l.positioners.size(), 2u);
  EXPECT_EQ(l.positioners[0].id, 7);
  EXPECT_DOUBLE_EQ(l.positioners[0].base.x(), 1.5);
  EXPECT_EQ(l.positioners[1].line, 5);
  EXPECT_TRUE(l.positioners[1].enabled);
  EXPECT_FALSE(l.positioners[1].start.has_value());
}

// Files as spreadsheets and Windows editors save them: a UTF-8 byte-order mark, CRLF line ends,
// spaces around the header names. Each read as the plain file is, and each alone.
TEST(Readers, ByteOrderMarkCrlfAndSpacedHeadersReadAsThePlainFile) {
  const std::string plain = "id,x_mm,y_mm\n7,1.5,2.5\n8,-3,4\n";
  const Layout want = read_layout(file(plain));
  for (const std::string& text :
       {"\xEF\xBB\xBF" + plain, std::string("id,x_mm,y_mm\r\n7,1.5,2.5\r\n8,-3,4\r\n"),
        std::string(" id , x_mm ,y_mm \n7,1.5,2.5\n8,-3,4\n"),
        "\xEF\xBB\xBF" + std::string(" id ,x_mm,y_mm\r\n7,1.5,2.5\r\n8,-3,4\r\n")}) {
    SCOPED_TRACE(text);
    const Layout l = read_layout(file(text));
    ASSERT_EQ(l.positioners.size(), 2u);
    for (size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(l.positioners[k].id, want.positioners[k].id);
      EXPECT_EQ(l.positioners[k].base, want.positioners[k].base);
      EXPECT_EQ(l.positioners[k].line, want.positioners[k].line);
    }
  }
  const TargetSet t = read_targets(file("\xEF\xBB\xBFid,x_mm,y_mm,parity\r\n7,1,2,L\r\n"));
  ASSERT_EQ(t.targets.size(), 1u);
  EXPECT_EQ(t.targets[0].id, 7);
  EXPECT_EQ(t.targets[0].parity, Parity::kL);
  // Only a mark at the very start is one: elsewhere the bytes are part of a cell.
  EXPECT_THROW(read_layout(file("id,x_mm,y_mm\n\xEF\xBB\xBF"
                                "7,1.5,2.5\n")),
               InputError);
}

TEST(Readers, LayoutErrorsNameFileLineAndField) {
  std::string p = file("id,x_mm\n1,2\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(p), InputError, p + ":1: missing column 'y_mm'");
  p = file("id,x_mm,y_mm\n1,2,3\n2,abc,3\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(p), InputError,
                                  p + ":3: column 'x_mm': expected a finite number, got 'abc'");
  p = file("id,x_mm,y_mm\n1,2,nan\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(p), InputError, ":2: column 'y_mm'");
  p = file("id,x_mm,y_mm\n1,2,inf\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(p), InputError, ":2: column 'y_mm'");
  p = file("id,x_mm,y_mm\n1,2,3\n1,4,5\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(p), InputError,
                                  ":3: duplicate id 1 (first on line 2)");
  p = file("id,x_mm,y_mm\n1,2\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(p), InputError,
                                  ":2: expected 3 cells as in the header, got 2");
  p = file("");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(p), InputError, "empty file");
  p = file(std::string("id,x\0\x01\x02", 8));
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(p), InputError, "binary data");
  p = file("id,x_mm,y_mm,enabled\n1,2,3,yes\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(p), InputError,
                                  ":2: column 'enabled': expected 1 or 0");
  p = file("id,x_mm,y_mm,alpha_deg\n1,2,3,4\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(p), InputError,
                                  "give both 'alpha_deg' and 'beta_deg'");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout("/nonexistent/l.csv"), InputError,
                                  "/nonexistent/l.csv: cannot open");
}

TEST(Readers, TargetErrors) {
  std::string p = file("id,x_mm,y_mm,parity\n1,2,3,Q\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_targets(p), InputError,
                                  ":2: column 'parity': expected L, R or empty, got 'Q'");
  p = file("id,x_mm,y_mm\n1,2,3\n1,2,3\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_targets(p), InputError, ":3: a second target for id 1");
}

TEST(Readers, SceneChecksIdsRangesAndAnnulus) {
  const Model model = load_model("moons");
  const std::string dir = temp_dir();
  write_text(dir + "/l.csv", "id,x_mm,y_mm\n1,0,0\n2,25.2587,0\n");
  write_text(dir + "/t.csv", "id,x_mm,y_mm\n1,20,0\n3,0,0\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(
      make_scene(model, read_layout(dir + "/l.csv"), read_targets(dir + "/t.csv")), InputError,
      "/t.csv:3: unknown id 3");
  write_text(dir + "/t.csv", "id,x_mm,y_mm\n1,30,0\n");
  try {
    make_scene(model, read_layout(dir + "/l.csv"), read_targets(dir + "/t.csv"));
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), ExitCode::kInvalidScene);
    EXPECT_NE(std::string(e.what()).find(
                  "/t.csv:2: target of positioner 1 is 30.000 mm from its base, outside the "
                  "patrol annulus [9.000, 25.000] mm (misses by 5.000 mm)"),
              std::string::npos)
        << e.what();
  }
  write_text(dir + "/l.csv", "id,x_mm,y_mm,alpha_deg,beta_deg\n1,0,0,90,10\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(
      make_scene(model, read_layout(dir + "/l.csv"), TargetSet{}), InputError,
      "/l.csv:2: positioner 1: start pose (90.000, 10.000) deg is outside the joint ranges");
}

TEST(Readers, LayoutsAndTargetsRoundTrip) {
  Layout l;
  l.origin = "mem";
  l.positioners.push_back(
      testing::layout_entry(3, Vec2(1.25, -2.5), JointPose{0.5, 3.0}, false, 0.1));
  l.positioners.push_back(testing::layout_entry(4, Vec2(30, 0)));
  const std::string dir = temp_dir();
  write_layout(dir + "/l.csv", l);
  const Layout back = read_layout(dir + "/l.csv");
  ASSERT_EQ(back.positioners.size(), 2u);
  EXPECT_FALSE(back.positioners[0].enabled);
  EXPECT_NEAR(back.positioners[0].start->beta, 3.0, 1e-7);
  EXPECT_FALSE(back.positioners[1].start.has_value());
  TargetSet t;
  t.targets.push_back({3, Vec2(5, 6), Parity::kL, 2, 0});
  write_targets(dir + "/t.csv", t);
  const TargetSet tb = read_targets(dir + "/t.csv");
  ASSERT_EQ(tb.targets.size(), 1u);
  EXPECT_EQ(tb.targets[0].parity, Parity::kL);
  EXPECT_DOUBLE_EQ(tb.targets[0].priority, 2);
}

TEST(Readers, TrajectoryRoundTripIsExact) {
  Layout l;
  l.origin = "mem";
  l.positioners.push_back(testing::layout_entry(2, Vec2(0, 0)));
  l.positioners.push_back(testing::layout_entry(1, Vec2(25, 0)));
  Trajectory tr;
  tr.positioners = 2;
  tr.times = {0, 0.05, 0.1};
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 2; ++i) {
      tr.alpha.push_back(quantize_angle(0.123456789 * (k + 1) + i));
      tr.beta.push_back(quantize_angle(3.0 - 0.01 * k));
    }
  const std::string path = temp_dir() + "/traj.csv";
  write_trajectory(path, tr, l);
  const std::string text = testing::read_text(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "id,t_s,alpha_deg,beta_deg");
  EXPECT_EQ(text.substr(text.find('\n') + 1, 2), "1,");  // sorted by id
  const Trajectory back = read_trajectory(path, l);
  EXPECT_EQ(back.times.size(), 3u);
  EXPECT_EQ(back.alpha, tr.alpha);  // bit for bit: the planner checks what the file says
  EXPECT_EQ(back.beta, tr.beta);
}

TEST(Readers, TrajectoryErrors) {
  Layout l;
  l.origin = "layout.csv";
  l.positioners.push_back(testing::layout_entry(1, Vec2(0, 0)));
  l.positioners.push_back(testing::layout_entry(2, Vec2(25, 0)));
  std::string p = file("id,t_s,alpha_deg,beta_deg\n1,0,0,180\n1,0.1,0,180\n2,0,0,180\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_trajectory(p, l), InputError,
                                  "positioner 2 has 1 samples, expected 2");
  p = file("id,t_s,alpha_deg,beta_deg\n1,0,0,180\n2,0,0,180\n1,0.1,0,180\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_trajectory(p, l), InputError,
                                  ":4: rows must be sorted by id then t");
  p = file("id,t_s,alpha_deg,beta_deg\n1,0,0,180\n9,0,0,180\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_trajectory(p, l), InputError, ":3: unknown id 9");
  p = file("id,t_s,alpha_deg,beta_deg\n1,0,0,180\n1,0,0,180\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_trajectory(p, l), InputError,
                                  ":3: column 't_s': times must increase");
  p = file("id,t_s,alpha_deg,beta_deg\n1,0,0,nan\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_trajectory(p, l), InputError, ":2: column 'beta_deg'");
}

TEST(Readers, MoveStartsAndEndsOfATrajectory) {
  // Three positioners over five samples: one moves at samples 1-2 and 3-4, one never, one only
  // into the last sample.
  Trajectory tr;
  tr.positioners = 3;
  const double a[5][3] = {{0, 1, 2}, {0, 1, 2}, {0.1, 1, 2}, {0.1, 1, 2}, {0.2, 1, 2.5}};
  for (int k = 0; k < 5; ++k) {
    tr.times.push_back(0.05 * k);
    for (int i = 0; i < 3; ++i) {
      tr.alpha.push_back(a[k][i]);
      tr.beta.push_back(3.0);
    }
  }
  EXPECT_EQ(move_starts(tr), (std::vector<long>{1, LONG_MAX, 3}));
  EXPECT_EQ(move_ends(tr), (std::vector<long>{4, 0, 4}));
}

TEST(Readers, JoinedPathsSplitAtEveryPlus) {
  using V = std::vector<std::string>;
  EXPECT_EQ(split_joined_paths("fp-metrology.csv"), V{"fp-metrology.csv"});
  EXPECT_EQ(split_joined_paths("map.txt+fid.csv+lim.csv"), (V{"map.txt", "fid.csv", "lim.csv"}));
  EXPECT_EQ(split_joined_paths("a+"), (V{"a", ""}));
  EXPECT_EQ(split_joined_paths(""), V{""});
}

}  // namespace
}  // namespace fibertwin
