// The communicator of a build with MPI (Open MPI from Debian): MPI_COMM_WORLD.
#include <mpi.h>

#include <algorithm>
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

void Communicator::sum(ExactSum* sums, int count) const {
  if (size_ == 1) return;
  // Normalised, each digit is below 2^32: the int64 sums of up to 2^31 ranks cannot overflow.
  std::vector<std::int64_t> words(std::size_t(count) * ExactSum::words);
  for (int s = 0; s < count; ++s) {
    sums[s].normalize();
    std::copy_n(sums[s].data(), ExactSum::words, words.data() + std::size_t(s) * ExactSum::words);
  }
  MPI_Allreduce(MPI_IN_PLACE, words.data(), int(words.size()), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
  for (int s = 0; s < count; ++s) {
    std::copy_n(words.data() + std::size_t(s) * ExactSum::words, ExactSum::words, sums[s].data());
    sums[s].normalize();
  }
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

std::int64_t Communicator::min(std::int64_t value) const {
  if (size_ > 1) MPI_Allreduce(MPI_IN_PLACE, &value, 1, MPI_INT64_T, MPI_MIN, MPI_COMM_WORLD);
  return value;
}

void Communicator::max_to_root(std::vector<std::uint8_t>& bytes) const {
  if (size_ == 1) return;
  const int count = int(bytes.size());
  if (rank_ == 0) MPI_Reduce(MPI_IN_PLACE, bytes.data(), count, MPI_UNSIGNED_CHAR, MPI_MAX, 0, MPI_COMM_WORLD);
  else MPI_Reduce(bytes.data(), nullptr, count, MPI_UNSIGNED_CHAR, MPI_MAX, 0, MPI_COMM_WORLD);
}

std::vector<std::int64_t> Communicator::gather_all(const std::vector<std::int64_t>& mine) const {
  if (size_ == 1) return mine;
  const std::size_t ranks = std::size_t(size_);
  std::vector<int> counts(ranks), displs(ranks, 0);
  const int count = int(mine.size());
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  for (std::size_t r = 1; r < counts.size(); ++r) displs[r] = displs[r - 1] + counts[r - 1];
  std::vector<std::int64_t> all(std::size_t(displs.back() + counts.back()));
  MPI_Allgatherv(mine.data(), count, MPI_INT64_T, all.data(), counts.data(), displs.data(), MPI_INT64_T,
                 MPI_COMM_WORLD);
  return all;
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

void Communicator::return_to_owners(const Decomposition& d, std::uint8_t* flags) const {
  if (!d.distributed()) return;
  const std::size_t peers = d.peers.size();
  std::vector<std::vector<std::uint8_t>> out(peers), in(peers);
  std::vector<MPI_Request> requests(2 * peers);
  for (std::size_t p = 0; p < peers; ++p) {
    const Decomposition::Peer& peer = d.peers[p];
    in[p].resize(peer.send.size());
    MPI_Irecv(in[p].data(), int(in[p].size()), MPI_BYTE, peer.rank, 1, MPI_COMM_WORLD, &requests[p]);
    for (const std::int32_t g : peer.recv) out[p].push_back(flags[g]);
    MPI_Isend(out[p].data(), int(out[p].size()), MPI_BYTE, peer.rank, 1, MPI_COMM_WORLD, &requests[peers + p]);
  }
  MPI_Waitall(int(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  for (std::size_t p = 0; p < peers; ++p) {
    const std::vector<std::int32_t>& send = d.peers[p].send;
    for (std::size_t i = 0; i < send.size(); ++i)
      if (in[p][i] && !flags[send[i]]) flags[send[i]] = 2;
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
