// Campaigns over MPI (issue 11 item 5): fibertwin-mpi under mpirun spreads the fields over its
// ranks and prints the table one process prints (the plan times aside). Skipped when the build
// has no MPI (the sanitizer build, or no libopenmpi-dev).
#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

#ifdef FIBERTWIN_MPI_BINARY
// The table without its plan_s column (the last but one): the fields' outcomes.
std::string outcomes(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) {
    const size_t error = line.rfind(','), plan_s = line.rfind(',', error - 1);
    out += line.substr(0, plan_s) + line.substr(error) + "\n";
  }
  return out;
}
#endif

TEST(Mpi, ACampaignOverTwoRanksGivesTheTableOfOneProcess) {
#ifndef FIBERTWIN_MPI_BINARY
  GTEST_SKIP() << "built without MPI (tools/setup installs libopenmpi-dev)";
#else
  // OpenMPI refuses root (CI runs as root) unless told.
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const std::string dir = testing::temp_dir();
  const std::string fields = " campaign --hex 19 --seeds 1 5 --parities alternate --quiet --out ";
  std::string out;
  ASSERT_EQ(testing::run_fibertwin(fields + dir + "/one.csv", &out), 0) << out;
  ASSERT_EQ(
      testing::run_command(
          "mpirun -np 2 --oversubscribe " FIBERTWIN_MPI_BINARY + fields + dir + "/two.csv", &out),
      0)
      << out;
  EXPECT_NE(out.find("fields spread over 2 MPI ranks"), std::string::npos) << out;
  EXPECT_NE(out.find("campaign: 5 fields, 95 feasible targets"), std::string::npos) << out;
  const std::string one = testing::read_text(dir + "/one.csv");
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 6) << one;
  EXPECT_EQ(outcomes(testing::read_text(dir + "/two.csv")), outcomes(one));
  // Only campaigns run over ranks.
  EXPECT_EQ(testing::run_command(FIBERTWIN_MPI_BINARY " plan --hex 7", &out), 2) << out;
  EXPECT_NE(out.find("fibertwin-mpi runs `campaign`"), std::string::npos) << out;
#endif
}

}  // namespace
}  // namespace fibertwin
