// fibertwin-mpi: `fibertwin campaign` with its fields spread over MPI ranks (issue 11 item 5):
//   mpirun -np 4 fibertwin-mpi campaign --seeds 1 100 ...
// Field k is planned by rank k mod size; every rank's rows are gathered and rank 0 prints the
// table, the same as one process gives (tools/fibertwin/campaign_ranks.h). The other commands
// stay with `fibertwin`, which never links MPI.
#include <mpi.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "tools/fibertwin/campaign_ranks.h"
#include "tools/fibertwin/commands.h"

namespace {

std::vector<std::string> all_gather(const std::string& mine) {
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const int length = static_cast<int>(mine.size());
  std::vector<int> lengths(static_cast<size_t>(size)), offsets(static_cast<size_t>(size));
  MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
  int total = 0;
  for (int r = 0; r < size; ++r) {
    offsets[static_cast<size_t>(r)] = total;
    total += lengths[static_cast<size_t>(r)];
  }
  std::vector<char> all(static_cast<size_t>(total));
  MPI_Allgatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(),
                 MPI_CHAR, MPI_COMM_WORLD);
  std::vector<std::string> out;
  for (int r = 0; r < size; ++r)
    out.emplace_back(all.data() + offsets[static_cast<size_t>(r)],
                     static_cast<size_t>(lengths[static_cast<size_t>(r)]));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "campaign") != 0) {
    std::fprintf(stderr,
                 "fibertwin-mpi runs `campaign` over MPI ranks (mpirun -np N fibertwin-mpi "
                 "campaign ...); every other command is fibertwin's\n");
    return 2;
  }
  MPI_Init(&argc, &argv);
  fibertwin::cli::CampaignRanks ranks;
  MPI_Comm_rank(MPI_COMM_WORLD, &ranks.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks.size);
  ranks.all_gather = all_gather;
  fibertwin::cli::set_campaign_ranks(ranks);
  const int code = fibertwin::cli::run_cli(argc, argv);
  MPI_Finalize();
  return code;
}
