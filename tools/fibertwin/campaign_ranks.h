// How `fibertwin campaign` shares its fields between processes: one process by default; under
// MPI (`mpirun ... fibertwin-mpi campaign`, tools/fibertwin/main_mpi.cpp) field k is planned by
// rank k mod size and every rank's rows are gathered, so each rank ends with the whole table
// and rank 0 prints it: the same table as one process.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace fibertwin::cli {

struct CampaignRanks {
  int rank = 0, size = 1;
  /// Every rank's `mine` (in rank order), on every rank; unused when size is 1.
  std::function<std::vector<std::string>(const std::string& mine)> all_gather;
};

/// The ranks the campaign command runs on (set once, before run_cli, by an MPI main).
void set_campaign_ranks(CampaignRanks ranks);
const CampaignRanks& campaign_ranks();

}  // namespace fibertwin::cli
