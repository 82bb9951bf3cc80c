// The communicator of a build with MPI (Open MPI from Debian): MPI_COMM_WORLD.
#include <mpi.h>

#include <cstdlib>

#include "orthopd/discretization/communicator.hpp"

namespace orthopd {

namespace {
Communicator& world_instance() {
  static Communicator w;
  return w;
}

std::vector<int> counts_of(const std::vector<std::size_t>& first, std::size_t scale, std::vector<int>& displs) {
  std::vector<int> counts(first.size() - 1);
  displs.resize(counts.size());
  for (std::size_t r = 0; r + 1 < first.size(); ++r) {
    counts[r] = int((first[r + 1] - first[r]) * scale);
    displs[r] = int(first[r] * scale);
  }
  return counts;
}
}  // namespace

const Communicator& Communicator::world() { return world_instance(); }

void Communicator::sum(std::int64_t* values, int count) const {
  if (size_ > 1) MPI_Allreduce(MPI_IN_PLACE, values, count, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
}

bool Communicator::any(bool value) const {
  if (size_ == 1) return value;
  int v = value ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
  return v != 0;
}

int Communicator::max(int value) const {
  if (size_ > 1) MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  return value;
}

void Communicator::exchange(const Decomposition& d, std::initializer_list<double*> arrays) const {
  if (!d.distributed()) return;
  const std::size_t peers = d.peers.size(), n_arrays = arrays.size();
  send_.resize(peers);
  recv_.resize(peers);
  std::vector<MPI_Request> requests(2 * peers);
  for (std::size_t p = 0; p < peers; ++p) {
    const Decomposition::Peer& peer = d.peers[p];
    recv_[p].resize(peer.recv.size() * n_arrays);
    MPI_Irecv(recv_[p].data(), int(recv_[p].size()), MPI_DOUBLE, peer.rank, 0, MPI_COMM_WORLD, &requests[p]);
  }
  for (std::size_t p = 0; p < peers; ++p) {
    const Decomposition::Peer& peer = d.peers[p];
    std::vector<double>& buf = send_[p];
    buf.resize(peer.send.size() * n_arrays);
    std::size_t at = 0;
    for (const double* a : arrays)
      for (std::int32_t i : peer.send) buf[at++] = a[i];
    MPI_Isend(buf.data(), int(buf.size()), MPI_DOUBLE, peer.rank, 0, MPI_COMM_WORLD, &requests[peers + p]);
  }
  MPI_Waitall(int(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  for (std::size_t p = 0; p < peers; ++p) {
    std::size_t at = 0;
    for (double* a : arrays)
      for (std::int32_t i : d.peers[p].recv) a[i] = recv_[p][at++];
  }
}

void Communicator::gather_points(const Decomposition& d, double* values) const {
  if (!d.distributed()) return;
  std::vector<int> displs;
  const std::vector<int> counts = counts_of(d.first_point, 1, displs);
  MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, values, counts.data(), displs.data(), MPI_DOUBLE, MPI_COMM_WORLD);
}

void Communicator::gather_tiles(const Decomposition& d, std::uint8_t* bytes, std::size_t per_tile) const {
  if (!d.distributed()) return;
  std::vector<int> displs;
  const std::vector<int> counts = counts_of(d.first_tile, per_tile, displs);
  MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, bytes, counts.data(), displs.data(), MPI_BYTE, MPI_COMM_WORLD);
}

void Communicator::gather_shared(const Decomposition& d, std::initializer_list<double*> arrays) const {
  if (!d.distributed() || d.shared.empty()) return;
  // One collective for all arrays: rank r's block holds its shared points' values of the
  // first array, then of the second, ...
  const int n_arrays = int(arrays.size());
  std::vector<int> counts(d.shared_count.size()), displs(counts.size(), 0), first(counts.size(), 0);
  for (std::size_t r = 0; r < counts.size(); ++r) {
    counts[r] = d.shared_count[r] * n_arrays;
    if (r > 0) {
      displs[r] = displs[r - 1] + counts[r - 1];
      first[r] = first[r - 1] + d.shared_count[r - 1];
    }
  }
  shared_.resize(d.shared.size() * arrays.size());
  const std::size_t me = std::size_t(d.rank);
  std::size_t at = std::size_t(displs[me]);
  for (const double* a : arrays)
    for (int j = 0; j < d.shared_count[me]; ++j) shared_[at++] = a[d.shared[std::size_t(first[me] + j)]];
  MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, shared_.data(), counts.data(), displs.data(), MPI_DOUBLE,
                 MPI_COMM_WORLD);
  for (std::size_t r = 0; r < counts.size(); ++r) {
    at = std::size_t(displs[r]);
    for (double* a : arrays)
      for (int j = 0; j < d.shared_count[r]; ++j) a[d.shared[std::size_t(first[r] + j)]] = shared_[at++];
  }
}

MpiSession::MpiSession(int& argc, char**& argv) {
  int provided = 0;
  // Only the main thread calls MPI; OpenMP threads compute between the calls.
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  Communicator& w = world_instance();
  MPI_Comm_rank(MPI_COMM_WORLD, &w.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &w.size_);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

void MpiSession::abort(int code) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

bool built_with_mpi() { return true; }

}  // namespace orthopd
