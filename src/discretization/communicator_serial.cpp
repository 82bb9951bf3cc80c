// The communicator of a build without MPI: one rank, nothing to send.
#include <cstdlib>

#include "orthopd/discretization/communicator.hpp"

namespace orthopd {

const Communicator& Communicator::world() {
  static const Communicator one;
  return one;
}

void Communicator::sum(std::int64_t*, int) const {}
void Communicator::sum(ExactSum*, int) const {}
bool Communicator::any(bool value) const { return value; }
int Communicator::max(int value) const { return value; }
std::int64_t Communicator::min(std::int64_t value) const { return value; }
void Communicator::max_to_root(std::vector<std::uint8_t>&) const {}
std::vector<std::int64_t> Communicator::gather_all(const std::vector<std::int64_t>& mine) const { return mine; }
void Communicator::exchange(const Decomposition&, std::initializer_list<double*>) const {}
void Communicator::return_to_owners(const Decomposition&, std::uint8_t*) const {}
void Communicator::gather_points(const Decomposition&, double*) const {}
void Communicator::gather_tiles(const Decomposition&, std::uint8_t*, std::size_t) const {}

MpiSession::MpiSession(int&, char**&) {}
MpiSession::~MpiSession() = default;
void MpiSession::abort(int code) { std::exit(code); }

bool built_with_mpi() { return false; }

}  // namespace orthopd
