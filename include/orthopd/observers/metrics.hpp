#pragma once
// The crack-time metrics of docs/model.md section 13, observed at the sampling steps.

#include <cstdint>
#include <optional>
#include <vector>

#include "orthopd/model/archive.hpp"
#include "orthopd/model/model.hpp"

namespace orthopd {

struct CrackTimes {
  std::optional<double> t_break;      // first bond broken by stretch
  Vec2 break_where{0, 0};             // midpoint of that bond (first in canonical order)
  std::optional<double> t_init;       // damage points first exceed their count at t = 0
  std::optional<double> t_init_flaw;  // same, counting points within delta of a flaw
  std::optional<double> t_edge;       // a damaged cluster from a flaw comes within delta of an edge
  std::optional<double> t_fail;       // no path of intact bonds between undamaged points joins the grips
  void visit(Archive& a);             // for checkpoints
};

// Where the cracks run, from the bonds broken by stretch: a bond breaks across its crack,
// so the crack runs perpendicular to the dominant direction of the broken bonds.
struct CrackPath {
  double at = 0;                      // s, when it was taken: at t_fail, or at the end
  std::size_t broken_by_stretch = 0;  // pairs
  double direction_deg = 0;           // crack direction from +x, in [0, 180)
  double alignment = 0;               // 0: broken bonds in all directions, 1: all parallel
  double damage_y_rms = 0;            // m, rms distance from y = 0 of the new damage points
  double damage_x_rms = 0;            // m, the same from x = 0
  void visit(Archive& a);             // for checkpoints
};

struct DamageCount {
  double t = 0;
  std::int64_t count = 0;
  void visit(Archive& a);  // for checkpoints
};

class CrackObserver {
 public:
  explicit CrackObserver(const Model& model);

  // Call at step time t when any bond broke by stretch in that step (t_fail's search then
  // runs again at the next sample).
  void bonds_broke(double t, const Bonds& bonds_now);
  // Call at every sampling step with the current damage field.
  void sample(double t, const std::vector<double>& phi);

  const CrackTimes& times() const { return state_.times; }
  std::int64_t damage_points(const std::vector<double>& phi) const;
  std::int64_t initial_damage_points() const { return state_.initial_all; }
  CrackPath path(const std::vector<double>& phi) const;

  // What the observer has learned so far (its state at t = 0 comes from the model): a
  // checkpoint saves it through visit() (archive.hpp) and the observation continues bit
  // for bit.
  struct State {
    CrackTimes times;
    bool first_sample = true;
    std::vector<std::uint8_t> initially_damaged;  // per stored point
    std::int64_t initial_all = 0, initial_flaw = 0, last_cluster_count = -1, last_damage_count = -1;
    bool bonds_broke_since_search = false;  // since t_fail's last search (bonds_broke)
    void visit(Archive& a);
  };
  State& state() { return state_; }

 private:
  bool cluster_reaches_edge(const std::vector<double>& phi) const;
  bool grips_disconnected(const std::vector<double>& phi) const;

  const Model& model_;
  std::vector<std::uint8_t> initially_intact_;  // Bonds::intact at t = 0 (bit per slot)
  enum GripEnd : std::uint8_t { negative_grip = 1, positive_grip = 2 };
  std::vector<std::uint8_t> grip_ends_;  // per point: the grips it is in (t_fail's walk, from - to +)
  bool broke_since_start(const Bonds& bonds, std::size_t i, std::size_t k) const;
  State state_;
};

}  // namespace orthopd
