#pragma once
// The checkpoint's serialiser. A component's checkpointed state is written and read field by
// field, each under its name, so the file does not depend on how a compiler lays out a
// struct, and a field added, renamed or moved is found out (the reader names it) instead of
// being read as another. A state names its fields once, in visit(Archive&), for both ways.
// The visit functions of the components are alike in shape (a list of a.field(name,
// member) lines) but each lists its own state; metrics.json's blocks of the same values
// (run_report.cpp) carry other keys, with units.
//
// Each field is its name (u8 length, then its bytes), a type tag (u8) and its value:
//   integer (i64), real (f64), flag (u8), optional real (u8 present, f64), text (u64 length,
//   bytes), per-point reals or bytes (u64 length, values: points in canonical order, the
//   row-major lattice, so a run may continue with another storage order), bond states (u64
//   length, a byte per slot of every point in canonical order), a group (its fields, then
//   an end tag) and a list of groups (u64 count, then the groups). Little-endian throughout.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "orthopd/scene/scene.hpp"
#include "orthopd/support/aligned_vector.hpp"

namespace orthopd {

struct Bonds;
struct Lattice;

class Archive {
 public:
  virtual ~Archive() = default;
  virtual bool reading() const = 0;

  virtual void field(std::string_view name, std::int64_t& v) = 0;
  virtual void field(std::string_view name, double& v) = 0;
  virtual void field(std::string_view name, bool& v) = 0;
  virtual void field(std::string_view name, std::optional<double>& v) = 0;
  virtual void field(std::string_view name, std::string& v) = 0;
  void field(std::string_view name, std::size_t& v);
  void field(std::string_view name, Vec2& v);

  // One value per stored point; `may_be_empty`: an empty array (not computed yet) is valid.
  virtual void per_point(std::string_view name, AlignedVector<double>& v) = 0;
  virtual void per_point(std::string_view name, std::vector<double>& v, bool may_be_empty) = 0;
  virtual void per_point(std::string_view name, std::vector<std::uint8_t>& v, bool may_be_empty) = 0;
  // The intact bit of every bond slot (Bonds::intact), read into the bonds' own layout.
  virtual void bond_states(std::string_view name, Bonds& bonds) = 0;

  template <class T>
  void group(std::string_view name, T& value) {
    begin_group(name);
    value.visit(*this);
    end_group();
  }
  template <class T>
  void list(std::string_view name, std::vector<T>& values) {
    std::size_t n = values.size();
    begin_list(name, n);
    if (reading()) values.assign(n, T{});
    for (T& v : values) group("item", v);
  }

 protected:
  virtual void begin_group(std::string_view name) = 0;
  virtual void end_group() = 0;
  // Writing: states n; reading: sets it (checked against what is left of the file).
  virtual void begin_list(std::string_view name, std::size_t& n) = 0;
};

}  // namespace orthopd
