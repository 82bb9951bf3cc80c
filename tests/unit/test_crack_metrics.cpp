// The crack-time metrics of docs/model.md section 13 on damage fields built by hand: each
// expectation follows from the definition quoted beside it, not from a run of the solver.
//
// The plates are small (dx = 0.5 mm, delta = 3.015 dx: a family reaches 3 rows up or down,
// offsets up to (3, 0), (2, 2) and (1, 2); no (1, 3)). In lattice coordinates (ix, iy) from
// the lower left corner, a top-bottom grip is the 3 rows within delta of its edge
// (section 11): rows 0-2 and ny-3 .. ny-1.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>
#include <vector>

#include "orthopd/model/model.hpp"
#include "orthopd/observers/damage.hpp"
#include "orthopd/observers/metrics.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;

namespace {

constexpr double dx = 0.5e-3;
constexpr double t1 = 1e-7, t2 = 2e-7, t3 = 3e-7;  // sampling times after t = 0

struct Site {
  int ix, iy;
};

// A flawless elastic plate of nx x ny lattice sites, grips top and bottom.
Model plate(int nx, int ny) { return build_model(scenes::elastic_plate(nx * dx, ny * dx, dx)); }

// A 20 x 20 plate with a hole of radius 1.5 mm at its centre. Along row 10 (y = 0.25 mm):
// ix 13-15 lie within delta of the hole (near a flaw), ix 16 is near nothing, and ix 17-19
// lie within delta of the right edge (near an edge).
Model plate_with_hole() {
  Scene s = scenes::elastic_plate(20 * dx, 20 * dx, dx);
  s.holes.push_back({{0.0, 0.0}, 1.5e-3});
  return build_model(s);
}

std::int32_t at(const Model& m, Site s) {
  const std::int32_t i = m.lattice.find(s.ix, s.iy);
  EXPECT_GE(i, 0) << "no point at (" << s.ix << ", " << s.iy << ")";
  return i;
}

Site site_of(const Model& m, std::size_t i) { return {m.lattice.ix[i], m.lattice.iy[i]}; }

// Breaks both halves of every bond (p, q) for which cut(p, q) holds; cut must be symmetric.
std::size_t break_bonds(Model& m, const std::function<bool(Site, Site)>& cut) {
  std::size_t halves = 0;
  for (std::size_t i = 0; i < m.lattice.size(); ++i) {
    m.bonds.for_each_bond(i, [&](std::size_t k, std::int32_t j) {
      if (m.bonds.is_intact(i, k) && cut(site_of(m, i), site_of(m, std::size_t(j)))) {
        m.bonds.set_intact(i, k, false);
        ++halves;
      }
    });
  }
  return halves;
}

// A field with phi = value on the given sites and 0 elsewhere.
std::vector<double> field(const Model& m, const std::vector<Site>& sites, double value = 1.0) {
  std::vector<double> phi(m.lattice.size(), 0.0);
  for (Site s : sites) phi[std::size_t(at(m, s))] = value;
  return phi;
}

std::vector<Site> row(int iy, int from, int to) {
  std::vector<Site> r;
  for (int ix = from; ix <= to; ++ix) r.push_back({ix, iy});
  return r;
}

bool in(const std::vector<Site>& sites, Site s) {
  for (Site b : sites)
    if (b.ix == s.ix && b.iy == s.iy) return true;
  return false;
}

// A band of damage points whose own bonds are all broken (phi = 1 is consistent with that:
// section 10), the bonds over the band between points beside it left intact.
std::size_t break_bonds_of(Model& m, const std::vector<Site>& band) {
  return break_bonds(m, [&](Site p, Site q) { return in(band, p) || in(band, q); });
}

// A crack along the band: its points' bonds and every bond whose ends lie strictly on
// opposite sides of the line side(s) = 0 (side returns twice the signed offset, so the
// band's own points give 0).
std::size_t cut_along(Model& m, const std::vector<Site>& band, const std::function<int(Site)>& side) {
  return break_bonds(m, [&](Site p, Site q) { return in(band, p) || in(band, q) || side(p) * side(q) < 0; });
}

// Samples the plate as built (every bond intact, no damage) at t = 0 and then, at t1, the
// bonds the test broke and the given field: as in a run, the bonds break between samples.
CrackTimes times_after(Model& m, const std::vector<double>& phi) {
  const std::vector<std::uint8_t> broken = m.bonds.intact;
  m.bonds.intact = build_model(m.scene).bonds.intact;
  CrackObserver obs(m);
  obs.sample(0.0, std::vector<double>(m.lattice.size(), 0.0));
  m.bonds.intact = broken;
  obs.bonds_broke(t1, m.bonds);
  obs.sample(t1, phi);
  return obs.times();
}

// The band's damage points come first, with only their own bonds broken (t1); at t2 the
// bonds across the band's line break too (cut, symmetric), and no damage point is added.
// The observer is told of each break as a run tells it (bonds_broke).
// Returns t_fail: the sample at which the walk first finds the grips apart, if any.
std::optional<double> fail_time_when_bonds_across_break(Model& m, const std::vector<Site>& band,
                                                        const std::function<bool(Site, Site)>& cut) {
  CrackObserver obs(m);
  obs.sample(0.0, field(m, {}));
  break_bonds_of(m, band);
  obs.bonds_broke(t1, m.bonds);
  obs.sample(t1, field(m, band));
  break_bonds(m, cut);
  obs.bonds_broke(t2, m.bonds);
  obs.sample(t2, field(m, band));
  obs.sample(t3, field(m, band));
  return obs.times().t_fail;
}

// Bonds whose ends lie strictly on opposite sides of side(s) = 0.
std::function<bool(Site, Site)> across(std::function<int(Site)> side) {
  return [side](Site p, Site q) { return side(p) * side(q) < 0; };
}

// Whether t_fail fires for a crack along row iy of a 10 x 20 plate, across its width.
bool crack_along_row_separates(int iy) {
  Model m = plate(10, 20);
  const std::vector<Site> band = row(iy, 0, 9);
  cut_along(m, band, [iy](Site s) { return s.iy - iy; });
  return bool(times_after(m, field(m, band)).t_fail);
}

}  // namespace

// ---- t_fail. docs/model.md section 13: "t_fail fires at the first time that the points that
// are not damage points (phi <= 0.5) no longer connect one grip to the other through intact
// bonds: a band of damage points cuts the specimen."

TEST(CrackMetrics, OnePointWideStraightCrackSeparates) {
  // Row 10 of a 10 x 20 plate, every bond through it or across its line broken: no intact
  // bond joins a point below the row to one above it, so the grips are disconnected.
  Model m = plate(10, 20);
  const std::vector<Site> band = row(10, 0, 9);
  ASSERT_EQ(m.grips.negative.size(), 30u);  // rows 0-2
  ASSERT_EQ(m.grips.positive.size(), 30u);  // rows 17-19
  ASSERT_GT(cut_along(m, band, [](Site s) { return s.iy - 10; }), 0u);
  const CrackTimes t = times_after(m, field(m, band));
  ASSERT_TRUE(t.t_fail);
  EXPECT_EQ(*t.t_fail, t1);
}

TEST(CrackMetrics, OnePointWideBandWithBondsOverItIntactDoesNotSeparate) {
  // The same row of damage points, but only their own bonds broken: the bonds from row 9 to
  // rows 11 and 12 and from row 8 to row 11 (offsets (0, 2), (1, 2), (2, 2), (0, 3)) join
  // undamaged points over the band, so by the definition (connection "through intact
  // bonds") the grips are still connected, although "a band of damage points" spans the plate.
  Model m = plate(10, 20);
  const std::vector<Site> band = row(10, 0, 9);
  break_bonds_of(m, band);
  const CrackTimes t = times_after(m, field(m, band));
  EXPECT_TRUE(t.t_init);
  EXPECT_FALSE(t.t_fail);
}

TEST(CrackMetrics, BandOfDamagePointsSeparatesOnceNoBondReachesOverIt) {
  // With only the band points' bonds broken, the band separates when it is wider than any
  // bond can reach over: 2 rows (9-10) leave the (0, 3) bonds from row 8 to row 11; 3 rows
  // (9-11) leave none (row 8 to row 12 is 4 dx > delta).
  Model two = plate(10, 20), three = plate(10, 20);
  std::vector<Site> band2 = row(9, 0, 9), band3 = row(9, 0, 9);
  for (Site s : row(10, 0, 9)) band2.push_back(s), band3.push_back(s);
  for (Site s : row(11, 0, 9)) band3.push_back(s);
  break_bonds_of(two, band2);
  break_bonds_of(three, band3);
  EXPECT_FALSE(times_after(two, field(two, band2)).t_fail);
  EXPECT_TRUE(times_after(three, field(three, band3)).t_fail);
}

TEST(CrackMetrics, DamagePointsBlockTheWalkEvenWithTheirBondsIntact) {
  // The walk is "through intact bonds" between points that are not damage points: a band
  // three rows wide with phi = 0.6 and every bond intact leaves no bond between undamaged
  // points across it.
  Model m = plate(10, 20);
  std::vector<Site> band = row(9, 0, 9);
  for (int iy : {10, 11})
    for (Site s : row(iy, 0, 9)) band.push_back(s);
  EXPECT_TRUE(times_after(m, field(m, band, 0.6)).t_fail);
}

TEST(CrackMetrics, PhiOfExactlyOneHalfIsNotADamagePoint) {
  // "not damage points (phi <= 0.5)": the same band at phi = 0.5 is walked through. One
  // damage point elsewhere (a corner) makes the damage count nonzero.
  Model m = plate(10, 20);
  std::vector<Site> band = row(9, 0, 9);
  for (int iy : {10, 11})
    for (Site s : row(iy, 0, 9)) band.push_back(s);
  std::vector<double> phi = field(m, band, 0.5);
  phi[std::size_t(at(m, {0, 15}))] = 1.0;
  const CrackTimes t = times_after(m, phi);
  EXPECT_TRUE(t.t_init);
  EXPECT_FALSE(t.t_fail);
}

TEST(CrackMetrics, DiagonalOnePointWideCrackSeparates) {
  // A 45 degree crack through the points iy = ix + 5 (rows 5-14 of a 10 x 20 plate, clear of
  // both grips), every bond across the line broken. A one-point-wide diagonal band is where
  // a walk over 8-neighbours would leak: (ix + 1, iy) and (ix, iy + 1) are diagonal
  // neighbours on opposite sides. Their bond crosses the line, so it is broken, and no
  // intact bond is left between the sides.
  Model m = plate(10, 20);
  std::vector<Site> band;
  for (int ix = 0; ix < 10; ++ix) band.push_back({ix, ix + 5});
  ASSERT_GT(cut_along(m, band, [](Site s) { return s.iy - s.ix - 5; }), 0u);
  const CrackTimes t = times_after(m, field(m, band));
  ASSERT_TRUE(t.t_fail);
  EXPECT_EQ(*t.t_fail, t1);
}

TEST(CrackMetrics, DiagonalOnePointWideBandWithBondsOverItIntactDoesNotSeparate) {
  // The same diagonal band of damage points with only their own bonds broken: the bond
  // from (ix + 1, ix + 5) to (ix, ix + 6) joins the two sides between undamaged points, as
  // for the straight band, so the definition keeps the grips connected.
  Model m = plate(10, 20);
  std::vector<Site> band;
  for (int ix = 0; ix < 10; ++ix) band.push_back({ix, ix + 5});
  break_bonds_of(m, band);
  EXPECT_FALSE(times_after(m, field(m, band)).t_fail);
}

TEST(CrackMetrics, CrackAlongTheGripsInnerFaceSeparates) {
  // Row 3 is the first row outside the lower grip (rows 0-2): a crack along it touches the
  // grip layer and leaves every undamaged grip point below it.
  EXPECT_TRUE(crack_along_row_separates(3));
}

TEST(CrackMetrics, CrackThroughTheInnermostGripRowSeparates) {
  // Row 2 is the lower grip's inner row: its points are damage points, and the grip's rows
  // 0-1 are cut off, so no undamaged point of that grip connects to the other one.
  EXPECT_TRUE(crack_along_row_separates(2));
}

TEST(CrackMetrics, CrackInsideTheGripLeavesTheGripConnected) {
  // Row 1 lies inside the lower grip: the grip's row 2 is undamaged, belongs to the grip
  // ("the set of points whose centre lies within delta of its edge", section 11) and still
  // connects to the other grip, so the definition does not see a separation.
  EXPECT_FALSE(crack_along_row_separates(1));
}

TEST(CrackMetrics, CrackThatStopsOnePointShortDoesNotSeparate) {
  // Row 10, columns 0-8, bonds across the line cut left of x = 8.5 dx only: the point (9, 10)
  // is undamaged and keeps its bonds to (9, 9) and (9, 11), a path from grip to grip.
  Model m = plate(10, 20);
  const std::vector<Site> band = row(10, 0, 8);
  break_bonds(m, [&](Site p, Site q) {
    if (in(band, p) || in(band, q)) return true;
    if ((p.iy - 10) * (q.iy - 10) >= 0) return false;
    const double x = p.ix + double(10 - p.iy) / (q.iy - p.iy) * (q.ix - p.ix);  // where it crosses
    return x <= 8.5;
  });
  const CrackTimes t = times_after(m, field(m, band));
  EXPECT_TRUE(t.t_init);
  EXPECT_FALSE(t.t_fail);
}

TEST(CrackMetrics, CrackFromAHoleToBothEdgesSeparates) {
  // Row 10 of the plate with a hole, from the left edge to the hole and from the hole to
  // the right edge, every bond across y = row 10 broken: the hole closes the gap.
  Model m = plate_with_hole();
  std::vector<Site> band;
  for (int ix = 0; ix < 20; ++ix)
    if (m.lattice.find(ix, 10) >= 0) band.push_back({ix, 10});
  ASSERT_LT(band.size(), 20u);  // the hole removed some of the row
  cut_along(m, band, [](Site s) { return s.iy - 10; });
  EXPECT_TRUE(times_after(m, field(m, band)).t_fail);
}

TEST(CrackMetrics, CrackFromAHoleToOneEdgeDoesNotSeparate) {
  // Only the right half of the same crack: the plate left of the hole still joins the grips.
  Model m = plate_with_hole();
  std::vector<Site> band;
  for (int ix = 10; ix < 20; ++ix)
    if (m.lattice.find(ix, 10) >= 0) band.push_back({ix, 10});
  break_bonds(m, [&](Site p, Site q) {
    if (in(band, p) || in(band, q)) return true;
    return (p.iy - 10) * (q.iy - 10) < 0 && p.ix + q.ix >= 20;  // the bond's midpoint right of the centre
  });
  const CrackTimes t = times_after(m, field(m, band));
  EXPECT_TRUE(t.t_init);
  EXPECT_FALSE(t.t_fail);
}

TEST(CrackMetrics, FieldThatNeverSeparatesNeverFails) {
  // Damage growing over five samples, a crack from the left edge that never reaches the
  // right one, and scattered damage points: t_init at the first growth, t_fail never.
  Model m = plate(10, 20);
  CrackObserver obs(m);
  obs.sample(0.0, field(m, {}));
  std::vector<Site> scattered;
  for (int step = 1; step <= 5; ++step) {
    std::vector<Site> damaged = row(10, 0, step + 3);  // up to column 8
    scattered.push_back({step, 15});
    damaged.insert(damaged.end(), scattered.begin(), scattered.end());
    break_bonds(m, [&](Site p, Site q) {
      if (in(damaged, p) || in(damaged, q)) return true;
      if ((p.iy - 10) * (q.iy - 10) >= 0) return false;
      return p.ix + q.ix <= 2 * (step + 3);  // across the line left of the band's last point
    });
    obs.sample(step * t1, field(m, damaged));
  }
  ASSERT_TRUE(obs.times().t_init);
  EXPECT_EQ(*obs.times().t_init, t1);
  EXPECT_FALSE(obs.times().t_fail);
  EXPECT_FALSE(obs.times().t_edge);  // no flaw to grow a cluster from
}

TEST(CrackMetrics, DisconnectionByBondsAloneFiresAtTheSampleItHappens) {
  // Section 13: the search runs again when the damage points have changed or bonds broke
  // since the last search, so a disconnection made by bonds breaking between undamaged points, with no new
  // damage point, is seen at the sample where it happens.
  Model m = plate(10, 20);
  const std::vector<Site> band = row(10, 0, 9);
  CrackObserver obs(m);
  obs.sample(0.0, field(m, {}));
  break_bonds_of(m, band);
  obs.bonds_broke(t1, m.bonds);
  obs.sample(t1, field(m, band));  // bonds over the band intact: connected
  EXPECT_FALSE(obs.times().t_fail);
  cut_along(m, band, [](Site s) { return s.iy - 10; });
  obs.bonds_broke(t2, m.bonds);    // the run's call for a step in which bonds broke
  obs.sample(t2, field(m, band));  // disconnected, same damage points
  ASSERT_TRUE(obs.times().t_fail);
  EXPECT_EQ(*obs.times().t_fail, t2);
}

TEST(CrackMetrics, StraightBandSeparatesAtTheSampleItsCrossingBondsBreak) {
  // Row 10 of damage points; at t2 the bonds over it break as well.
  Model m = plate(10, 20);
  const auto t = fail_time_when_bonds_across_break(m, row(10, 0, 9), across([](Site s) { return s.iy - 10; }));
  ASSERT_TRUE(t);
  EXPECT_EQ(*t, t2);
}

TEST(CrackMetrics, DiagonalBandSeparatesAtTheSampleItsCrossingBondsBreak) {
  // The 45 degree band iy = ix + 5; at t2 every bond across its line breaks.
  Model m = plate(10, 20);
  std::vector<Site> band;
  for (int ix = 0; ix < 10; ++ix) band.push_back({ix, ix + 5});
  const auto t = fail_time_when_bonds_across_break(m, band, across([](Site s) { return s.iy - s.ix - 5; }));
  ASSERT_TRUE(t);
  EXPECT_EQ(*t, t2);
}

TEST(CrackMetrics, BandTouchingTheGripLayerSeparatesAtTheSampleItsCrossingBondsBreak) {
  // Row 3, the first row outside the lower grip (rows 0-2): the bonds across it join the
  // grip's points to the plate; once they break, the grip is cut off.
  Model m = plate(10, 20);
  const auto t = fail_time_when_bonds_across_break(m, row(3, 0, 9), across([](Site s) { return s.iy - 3; }));
  ASSERT_TRUE(t);
  EXPECT_EQ(*t, t2);
}

TEST(CrackMetrics, BandOnePointShortDoesNotSeparateWhenItsCrossingBondsBreak) {
  // Row 10, columns 0-8, the bonds across the line broken left of x = 8.5 dx only: the
  // undamaged point (9, 10) and its bonds to rows 9 and 11 still join the grips.
  Model m = plate(10, 20);
  const auto t = fail_time_when_bonds_across_break(m, row(10, 0, 8), [](Site p, Site q) {
    if ((p.iy - 10) * (q.iy - 10) >= 0) return false;
    return p.ix + double(10 - p.iy) / (q.iy - p.iy) * (q.ix - p.ix) <= 8.5;
  });
  EXPECT_FALSE(t);
}

TEST(CrackMetrics, CleanCutWithoutDamagePointsSeparates) {
  // Every bond across the line between rows 9 and 10 broken, no damage point (what Eq. 13
  // gives the points beside such a cut is checked: phi < 0.5): the undamaged points no
  // longer connect the grips through intact bonds, which is the definition; it needs no
  // damage point.
  Model m = plate(10, 20);
  break_bonds(m, [](Site p, Site q) { return (2 * p.iy - 19) * (2 * q.iy - 19) < 0; });
  std::vector<double> phi;
  compute_damage(m, phi);
  CrackObserver obs(m);
  EXPECT_EQ(obs.damage_points(phi), 0);
  const CrackTimes t = times_after(m, phi);
  EXPECT_FALSE(t.t_init);
  ASSERT_TRUE(t.t_fail);
  EXPECT_EQ(*t.t_fail, t1);
}

// ---- t_init. Section 13: "the number of damage points exceeds its value at t = 0".

TEST(CrackMetrics, InitiationCountsDamagePointsAgainstTheirNumberAtTimeZero) {
  Model m = plate(10, 20);
  CrackObserver obs(m);
  obs.sample(0.0, field(m, {{4, 10}, {5, 10}}));
  obs.sample(t1, field(m, {{6, 10}, {7, 10}}));  // other points, the same number
  EXPECT_FALSE(obs.times().t_init);
  std::vector<double> phi = field(m, {{4, 10}, {5, 10}});
  phi[std::size_t(at(m, {6, 10}))] = 0.5;  // not a damage point (phi > 0.5, section 10)
  obs.sample(t2, phi);
  EXPECT_FALSE(obs.times().t_init);
  obs.sample(t3, field(m, {{4, 10}, {5, 10}, {6, 10}}));
  ASSERT_TRUE(obs.times().t_init);
  EXPECT_EQ(*obs.times().t_init, t3);
  EXPECT_EQ(obs.initial_damage_points(), 2);
}

// ---- t_init_flaw. Section 13: "the same, counting only points near a flaw", near meaning
// "within delta of a hole's circle (|p - c| - R <= delta)".

TEST(CrackMetrics, FlawInitiationCountsOnlyPointsWithinDeltaOfTheHole) {
  Model m = plate_with_hole();
  ASSERT_TRUE(m.near_flaw[std::size_t(at(m, {15, 10}))]);
  ASSERT_FALSE(m.near_flaw[std::size_t(at(m, {16, 10}))]);
  CrackObserver obs(m);
  obs.sample(0.0, field(m, {}));
  obs.sample(t1, field(m, {{16, 10}}));  // |p| - R = 1.76 mm > delta = 1.51 mm
  EXPECT_EQ(obs.times().t_init, t1);
  EXPECT_FALSE(obs.times().t_init_flaw);
  obs.sample(t2, field(m, {{16, 10}, {15, 10}}));  // |p| - R = 1.26 mm
  ASSERT_TRUE(obs.times().t_init_flaw);
  EXPECT_EQ(*obs.times().t_init_flaw, t2);
}

TEST(CrackMetrics, FlawlessPlateHasNoFlawInitiationNorEdgeTime) {
  // No point is near a flaw, so neither count can grow.
  Model m = plate(10, 20);
  const CrackTimes t = times_after(m, field(m, row(10, 0, 9)));
  EXPECT_TRUE(t.t_init);
  EXPECT_FALSE(t.t_init_flaw);
  EXPECT_FALSE(t.t_edge);
}

// ---- t_edge. Section 13: "a cluster of points with phi > 0.2, joined when they are in each
// other's family and grown from the points near a flaw, contains a point near an edge"
// ("within delta of any outer edge").

TEST(CrackMetrics, ClusterFromTheHoleThatReachesTheEdgeZoneFiresEdgeTime) {
  Model m = plate_with_hole();
  ASSERT_TRUE(m.near_edge[std::size_t(at(m, {17, 10}))]);
  ASSERT_FALSE(m.near_edge[std::size_t(at(m, {16, 10}))]);
  // phi = 0.3: above the cluster threshold, below the damage-point one.
  const CrackTimes t = times_after(m, field(m, row(10, 13, 17), 0.3));
  ASSERT_TRUE(t.t_edge);
  EXPECT_EQ(*t.t_edge, t1);
  EXPECT_FALSE(t.t_init);  // no damage point
  EXPECT_FALSE(t.t_fail);
}

TEST(CrackMetrics, ClusterThatStopsOnePointShortOfTheEdgeZoneDoesNot) {
  Model m = plate_with_hole();
  EXPECT_FALSE(times_after(m, field(m, row(10, 13, 16), 0.3)).t_edge);
}

TEST(CrackMetrics, ClusterJoinsPointsAcrossAGapShorterThanTheHorizon) {
  // (15, 10) near the hole and (17, 10) near the edge are 2 dx apart, in each other's
  // family, so they form one cluster though (16, 10) is undamaged.
  Model m = plate_with_hole();
  EXPECT_TRUE(times_after(m, field(m, {{15, 10}, {17, 10}}, 0.3)).t_edge);
  // 4 dx apart ((13, 10) and (17, 10)): not in each other's family, two clusters.
  EXPECT_FALSE(times_after(m, field(m, {{13, 10}, {17, 10}}, 0.3)).t_edge);
}

TEST(CrackMetrics, ClusterThresholdIsStrict) {
  // phi = 0.2 is not above 0.2: the cluster (13-16, 10) at phi = 0.3 stops before (17, 10),
  // the only point of the row near the edge, at phi = 0.2.
  Model m = plate_with_hole();
  std::vector<double> phi = field(m, row(10, 13, 16), 0.3);
  phi[std::size_t(at(m, {17, 10}))] = 0.2;
  EXPECT_FALSE(times_after(m, phi).t_edge);
  phi[std::size_t(at(m, {17, 10}))] = 0.21;
  EXPECT_TRUE(times_after(m, phi).t_edge);
}

TEST(CrackMetrics, DamageAtTheEdgeAloneIsNotACrackFromAFlaw) {
  // Damage along the right edge and a band beside the grips, none near the hole.
  Model m = plate_with_hole();
  std::vector<Site> edge;
  for (int iy = 0; iy < 20; ++iy) edge.push_back({19, iy});
  for (Site s : row(3, 0, 19)) edge.push_back(s);
  const CrackTimes t = times_after(m, field(m, edge));
  EXPECT_TRUE(t.t_init);
  EXPECT_FALSE(t.t_init_flaw);
  EXPECT_FALSE(t.t_edge);
}

// ---- t_break. Section 13: "any bond breaks by stretch; t_break_where is the midpoint of
// the first newly broken bond in lattice order".

TEST(CrackMetrics, BreakTimeAndWhereAreThoseOfTheFirstNewlyBrokenBond) {
  // A pre-existing crack cuts bonds at t = 0 that come first in lattice order; they are not
  // newly broken. The bond (5, 12)-(5, 13) is broken later in the run but comes before
  // (2, 15)-(3, 15) in lattice order, so it names the place.
  Scene s = scenes::elastic_plate(10 * dx, 20 * dx, dx);
  s.cracks.push_back({{-1e-3, -3.5e-3}, {1e-3, -3.5e-3}});  // between rows 2 and 3
  Model m = build_model(s);
  ASSERT_GT(m.bonds.cut_by_cracks, 0u);
  CrackObserver obs(m);
  const auto bond = [](Site a, Site b) {
    return [=](Site p, Site q) {
      return (p.ix == a.ix && p.iy == a.iy && q.ix == b.ix && q.iy == b.iy) ||
             (p.ix == b.ix && p.iy == b.iy && q.ix == a.ix && q.iy == a.iy);
    };
  };
  ASSERT_EQ(break_bonds(m, bond({2, 15}, {3, 15})), 2u);
  ASSERT_EQ(break_bonds(m, bond({5, 12}, {5, 13})), 2u);
  obs.bonds_broke(t1, m.bonds);
  obs.bonds_broke(t2, m.bonds);  // later breaks do not move it
  ASSERT_TRUE(obs.times().t_break);
  EXPECT_EQ(*obs.times().t_break, t1);
  const std::size_t a = std::size_t(at(m, {5, 12})), b = std::size_t(at(m, {5, 13}));
  EXPECT_DOUBLE_EQ(obs.times().break_where[0], m.lattice.x[a]);
  EXPECT_DOUBLE_EQ(obs.times().break_where[1], 0.5 * (m.lattice.y[a] + m.lattice.y[b]));
}

// ---- crack_path. Section 13: "the crack direction, perpendicular to the principal axis of
// the orientation tensor sum n (x) n of the bonds broken by stretch, in [0, 180) from +x;
// the alignment of that tensor (0: broken bonds in every direction, 1: all parallel); and
// the rms distances (m) of the new damage points from the lines y = 0 and x = 0."

TEST(CrackPathMetric, VerticalBrokenBondsMakeAHorizontalCrack) {
  Model m = plate(10, 20);
  CrackObserver obs(m);
  obs.sample(0.0, field(m, {}));
  // Only the (0, 1) bonds between rows 9 and 10: n = (0, 1), all parallel.
  const std::size_t halves =
      break_bonds(m, [](Site p, Site q) { return p.ix == q.ix && std::abs(p.iy - q.iy) == 1 && p.iy + q.iy == 19; });
  ASSERT_EQ(halves, 20u);
  const CrackPath p = obs.path(field(m, {}));
  EXPECT_EQ(p.broken_by_stretch, 10u);
  EXPECT_NEAR(std::fmod(p.direction_deg + 90.0, 180.0) - 90.0, 0.0, 1e-9);
  EXPECT_GE(p.direction_deg, 0.0);
  EXPECT_LT(p.direction_deg, 180.0);
  EXPECT_NEAR(p.alignment, 1.0, 1e-12);
}

TEST(CrackPathMetric, BondsAlongMinus45DegreesMakeA45DegreeCrack) {
  Model m = plate(10, 20);
  CrackObserver obs(m);
  // Only the (1, -1) bonds across the line iy = ix + 5: n = (1, -1)/sqrt 2, crack at 45 deg.
  break_bonds(m, [](Site p, Site q) {
    return p.ix + p.iy == q.ix + q.iy && std::abs(p.ix - q.ix) == 1 && (p.iy - p.ix - 5) * (q.iy - q.ix - 5) < 0;
  });
  const CrackPath p = obs.path(field(m, {}));
  EXPECT_GT(p.broken_by_stretch, 0u);
  EXPECT_NEAR(p.direction_deg, 45.0, 1e-9);
  EXPECT_NEAR(p.alignment, 1.0, 1e-12);
}

TEST(CrackPathMetric, BondsBrokenInEveryDirectionHaveNoAlignment) {
  // Every bond of one interior point: its family is symmetric under the lattice's quarter
  // turn, so sum n (x) n is a multiple of the identity.
  Model m = plate(10, 20);
  CrackObserver obs(m);
  const std::vector<Site> centre{{5, 10}};
  break_bonds_of(m, centre);
  const CrackPath p = obs.path(field(m, centre));
  std::size_t family = 0;
  m.bonds.for_each_bond(std::size_t(at(m, centre[0])), [&](std::size_t, std::int32_t) { ++family; });
  EXPECT_EQ(p.broken_by_stretch, family);
  EXPECT_NEAR(p.alignment, 0.0, 1e-12);
}

TEST(CrackPathMetric, RmsDistancesCountOnlyNewDamagePoints) {
  Model m = plate(10, 20);
  CrackObserver obs(m);
  obs.sample(0.0, field(m, {{0, 0}}));  // damaged at t = 0: not new
  const std::vector<Site> band = row(10, 0, 9);
  std::vector<Site> all = band;
  all.push_back({0, 0});
  obs.sample(t1, field(m, all));
  const CrackPath p = obs.path(field(m, all));
  // Row 10 lies at y = 0.25 mm; its x are +-0.25, +-0.75, ..., +-2.25 mm.
  EXPECT_NEAR(p.damage_y_rms, 0.25e-3, 1e-15);
  double sx = 0;
  for (int ix = 0; ix < 10; ++ix) sx += std::pow((ix - 4.5) * dx, 2);
  EXPECT_NEAR(p.damage_x_rms, std::sqrt(sx / 10), 1e-15);
}
