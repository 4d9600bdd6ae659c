#include "core/communicator.h"

#include <algorithm>
#include <cstring>

namespace umbra {
namespace {

Communicator* g_default = nullptr;

}  // namespace

void LocalCommunicator::AllGatherBytes(const void* local, const std::vector<size_t>& bytes_per_rank,
                                       void* out) {
  if (!bytes_per_rank.empty() && bytes_per_rank[0] > 0 && out != local)
    std::memmove(out, local, bytes_per_rank[0]);
}

Communicator& DefaultCommunicator() {
  static LocalCommunicator local;
  return g_default ? *g_default : local;
}

ScopedDefaultCommunicator::ScopedDefaultCommunicator(Communicator* comm) : previous_(g_default) {
  g_default = comm;
}
ScopedDefaultCommunicator::~ScopedDefaultCommunicator() { g_default = previous_; }

IndexRange Partition(long count, int parts, int part, long granularity) {
  granularity = std::max(1L, granularity);
  const long groups = (count + granularity - 1) / granularity;
  const long base = groups / parts, extra = groups % parts;
  const long g0 = part * base + std::min<long>(part, extra);
  const long g1 = g0 + base + (part < extra ? 1 : 0);
  return {std::min(count, g0 * granularity), std::min(count, g1 * granularity)};
}

std::vector<IndexRange> Partitions(long count, int parts, long granularity) {
  std::vector<IndexRange> ranges(parts);
  for (int p = 0; p < parts; ++p) ranges[p] = Partition(count, parts, p, granularity);
  return ranges;
}

double OrderedSum(Communicator& comm, double local) {
  std::vector<double> all(comm.size());
  comm.AllGatherBytes(&local, std::vector<size_t>(comm.size(), sizeof(double)), all.data());
  double sum = 0.0;
  for (double v : all) sum += v;
  return sum;
}

}  // namespace umbra
