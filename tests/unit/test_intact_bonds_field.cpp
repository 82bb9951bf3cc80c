// output.fields = ["intact_bonds"]: per point, in the file's point order, a uint32 with bit k
// set while its bond along family offset k (/points/family_offsets) is intact. At rest an
// interior point has every bit of its family, a point beside a pre-existing crack lacks
// exactly the bonds the crack cuts, the masks do not depend on the storage order, nothing
// is written unless asked, and a family of more than 32 offsets is refused.
#include <gtest/gtest.h>

#include <bit>
#include <filesystem>
#include <map>

#include "orthopd/output/hdf5_file.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/test_files.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;
namespace fs = std::filesystem;

namespace {

Scene with_masks(Scene s, std::vector<double> at) {
  s.output.intact_bonds = true;
  s.output.snapshot_at = std::move(at);
  return s;
}

// The masks of every snapshot and the offsets, read back from fields.h5.
struct Masks {
  std::vector<std::int64_t> offsets;             // (K, 2) a, b
  std::vector<std::vector<std::int64_t>> masks;  // per snapshot, per point
  std::vector<std::int64_t> ix, iy;
};

Masks run_and_read(const Scene& s, PointOrder order = default_point_order) {
  Model m = build_model(s, order);
  const fs::path dir = test_files::fresh_dir("intact-bonds");
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.log = false;
  run_model(m, opt);
  const Hdf5File h5((dir / "fields.h5").string(), Hdf5File::Mode::read);
  Masks r{
      h5.read_integers("/points/family_offsets"), {}, h5.read_integers("/points/ix"), h5.read_integers("/points/iy")};
  for (const std::string& g : h5.children("/snapshots"))
    r.masks.push_back(h5.read_integers("/snapshots/" + g + "/intact_bonds"));
  fs::remove_all(dir);
  return r;
}

std::size_t point_at(const Masks& r, std::int64_t ix, std::int64_t iy) {
  for (std::size_t c = 0; c < r.ix.size(); ++c)
    if (r.ix[c] == ix && r.iy[c] == iy) return c;
  ADD_FAILURE() << "no point at (" << ix << ", " << iy << ")";
  return 0;
}

}  // namespace

TEST(IntactBondsField, InteriorPointAtRestHasEveryBondOfItsFamily) {
  const Scene s = with_masks(scenes::elastic_plate(), {0.0});
  const Stencil stencil = build_stencil(s.lattice.dx, s.lattice.horizon_ratio);
  const Masks r = run_and_read(s);
  ASSERT_EQ(r.offsets.size(), 2 * stencil.size());
  for (std::size_t k = 0; k < stencil.size(); ++k) {
    EXPECT_EQ(r.offsets[2 * k], stencil.a[k]) << "offset " << k;
    EXPECT_EQ(r.offsets[2 * k + 1], stencil.b[k]) << "offset " << k;
  }
  const std::int64_t full = (std::int64_t{1} << stencil.size()) - 1;
  ASSERT_EQ(r.masks.size(), 1u);
  EXPECT_EQ(r.masks[0][point_at(r, 20, 20)], full);
  // A corner point has the bonds that stay in the plate only: a >= 0 and b >= 0.
  std::int64_t corner = 0;
  for (std::size_t k = 0; k < stencil.size(); ++k)
    if (stencil.a[k] >= 0 && stencil.b[k] >= 0) corner |= std::int64_t{1} << k;
  EXPECT_EQ(r.masks[0][point_at(r, 0, 0)], corner);
}

TEST(IntactBondsField, PointsBesideACrackLackExactlyTheBondsItCuts) {
  Scene s = scenes::breaking_plate();  // 40 x 24 sites, crack from x = -2 to 2 mm on y = 0
  s.holes.clear();
  s = with_masks(s, {0.0});
  const Model m = build_model(s);
  const Masks r = run_and_read(s);
  const Stencil& st = m.stencil;
  const std::int64_t full = (std::int64_t{1} << st.size()) - 1;
  std::int64_t up = 0, down = 0;  // the offsets that cross y = 0 from below, from above
  for (std::size_t k = 0; k < st.size(); ++k) {
    if (st.b[k] > 0) up |= std::int64_t{1} << k;
    if (st.b[k] < 0) down |= std::int64_t{1} << k;
  }
  // Rows iy = 11 and 12 lie at y = -dx/2 and +dx/2; within 1.25 mm of x = 0 every bond to
  // the other side crosses the crack (|a| <= 2 when |b| >= 1), and no other bond does.
  for (std::int64_t ix = 18; ix <= 21; ++ix) {
    EXPECT_EQ(r.masks[0][point_at(r, ix, 11)], full & ~up) << "ix " << ix;
    EXPECT_EQ(r.masks[0][point_at(r, ix, 12)], full & ~down) << "ix " << ix;
  }
  // Over the plate, the set bits are each intact pair seen from both ends.
  std::size_t bits = 0;
  for (std::int64_t mask : r.masks[0]) bits += std::popcount(std::uint64_t(mask));
  EXPECT_GT(m.bonds.cut_by_cracks, 0u);
  EXPECT_EQ(bits, 2 * (m.bonds.pairs() - m.bonds.cut_by_cracks));
}

TEST(IntactBondsField, MasksDoNotDependOnTheStorageOrder) {
  const Scene s = with_masks(scenes::breaking_plate(), {0.0, 2e-6, 3e-6});
  std::vector<Masks> runs;
  for (PointOrder order : {PointOrder::column_strips, PointOrder::row_major, PointOrder::morton})
    runs.push_back(run_and_read(s, order));
  ASSERT_EQ(runs[0].masks.size(), 3u);
  EXPECT_NE(runs[0].masks[2], runs[0].masks[0]) << "no bond broke: the test would show nothing";
  for (std::size_t o = 1; o < runs.size(); ++o) {
    EXPECT_EQ(runs[o].offsets, runs[0].offsets) << "order " << o;
    EXPECT_EQ(runs[o].masks, runs[0].masks) << "order " << o;
  }
}

TEST(IntactBondsField, WrittenOnlyWhenAsked) {
  Scene s = scenes::breaking_plate();
  s.output.damage = true;
  s.output.snapshot_at = {0.0};
  Model m = build_model(s);
  const fs::path dir = test_files::fresh_dir("no-intact-bonds");
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.log = false;
  run_model(m, opt);
  const Hdf5File h5((dir / "fields.h5").string(), Hdf5File::Mode::read);
  EXPECT_FALSE(h5.exists("/points/family_offsets"));
  EXPECT_TRUE(h5.exists("/snapshots/000000/damage"));
  EXPECT_FALSE(h5.exists("/snapshots/000000/intact_bonds"));
  fs::remove_all(dir);
}

TEST(IntactBondsField, AFamilyOfMoreThan32OffsetsIsRefused) {
  Scene s = with_masks(scenes::elastic_plate(), {0.0});
  s.lattice.horizon_ratio = 4;  // 48 offsets
  try {
    build_model(s);
    FAIL() << "a family of 48 offsets was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("(test): output.fields = [\"intact_bonds\"] with lattice.horizon_ratio = 4 gives a family "
                        "of 48 offsets: must be at most 32"),
              std::string::npos)
        << what;
  }
  s.output.intact_bonds = false;
  EXPECT_NO_THROW(build_model(s));
}
