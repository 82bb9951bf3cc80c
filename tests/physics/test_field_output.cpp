// Field output: fields.h5 holds exactly the state the run had at each snapshot (read back
// through the HDF5 C API, compared bit for bit with what the run showed its sample hook),
// in an order that does not depend on the storage order; a run that fails or dies leaves
// every snapshot before it readable and the file marked incomplete; a scene that asks for
// nothing gets no field file and no images.
#include <gtest/gtest.h>

#include <bit>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "orthopd/observers/damage.hpp"
#include "orthopd/output/hdf5_file.hpp"
#include "orthopd/output/run_folder.hpp"
#include "orthopd/scene/scene_loader.hpp"
#include "orthopd/solvers/run.hpp"
#include "orthopd/support/errors.hpp"
#include "../common/test_files.hpp"
#include "../common/test_scenes.hpp"

using namespace orthopd;
namespace fs = std::filesystem;

namespace {

using test_files::fresh_dir;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  return true;
}

Scene with_fields(Scene s) {
  s.output.displacement = s.output.damage = s.output.velocity = true;
  s.output.snapshot_at = {0.0, 1e-6, 2.5e-6, 3e-6};
  s.output.images = true;
  s.output.image_at = {2e-6};
  s.output.image_scale = 2;
  return s;
}

// What the run showed its sample hook at a snapshot time, in canonical order.
struct Seen {
  std::vector<double> u, v, phi;
};

}  // namespace

TEST(FieldOutput, SnapshotsHoldTheRunsStateBitForBit) {
  const Scene s = with_fields(scenes::breaking_plate());
  Model m = build_model(s);
  const fs::path dir = fresh_dir("exact");
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.log = false;
  std::map<std::int64_t, Seen> seen;  // by step
  std::vector<std::int64_t> hook_damage_points;
  const RunResult r = run_model(m, opt, [&](double t, const Model& mm, const Fields& f) {
    std::vector<double> phi;
    compute_damage(mm, phi);
    std::int64_t count = 0;
    for (double p : phi) count += p > damage_point_threshold;
    hook_damage_points.push_back(count);
    const std::int64_t step = std::llround(t / mm.dt);
    for (double at : mm.scene.output.snapshot_at) {
      if (std::llround(at / mm.dt) != step) continue;
      Seen& x = seen[step];
      for (std::int32_t i : mm.lattice.canonical) {
        x.u.insert(x.u.end(), {f.ux[i], f.uy[i]});
        x.v.insert(x.v.end(), {f.vx[i], f.vy[i]});
        x.phi.push_back(phi[i]);
      }
    }
  });
  ASSERT_EQ(seen.size(), 4u);
  ASSERT_GT(r.damage_points_final, r.damage_points_initial) << "the plate must break for this test to mean much";

  const Hdf5File h5((dir / "fields.h5").string(), Hdf5File::Mode::read);
  EXPECT_EQ(h5.attribute_string("/", "format"), "orthopd-fields");
  EXPECT_EQ(h5.attribute_integer("/", "complete"), 1);
  EXPECT_EQ(h5.attribute_string("/", "status"), "complete");
  EXPECT_EQ(h5.attribute_string("/", "scene_hash"), scene_hash(s));
  EXPECT_EQ(h5.attribute_string("/", "scene_toml"), to_toml(s));
  EXPECT_EQ(nlohmann::json::parse(h5.attribute_string("/", "metrics_json"))["complete"], true);
  EXPECT_EQ(h5.attribute_double("/scene", "plate.width"), s.plate.width);
  EXPECT_EQ(h5.attribute_string("/scene", "output.fields"), "displacement, damage, velocity");
  const std::size_t n = m.lattice.size();
  EXPECT_EQ(h5.attribute_integer("/", "points"), static_cast<std::int64_t>(n));

  // Reference positions once, in canonical order.
  const std::vector<double> xy = h5.read_doubles("/points/xy");
  ASSERT_EQ(xy.size(), 2 * n);
  const std::vector<std::int64_t> ix = h5.read_integers("/points/ix");
  for (std::size_t k = 0; k < n; ++k) {
    const std::int32_t i = m.lattice.canonical[k];
    ASSERT_EQ(xy[2 * k], m.lattice.x[i]);
    ASSERT_EQ(xy[2 * k + 1], m.lattice.y[i]);
    ASSERT_EQ(ix[k], m.lattice.ix[i]);
  }

  // Each snapshot: the fields the hook saw at that step.
  const std::vector<std::int64_t> steps = h5.read_integers("/snapshot_steps");
  const std::vector<double> times = h5.read_doubles("/snapshot_times");
  ASSERT_EQ(steps.size(), 4u);
  EXPECT_EQ(h5.children("/snapshots"), (std::vector<std::string>{"000000", "000001", "000002", "000003"}));
  std::size_t k = 0;
  for (const auto& [step, x] : seen) {
    SCOPED_TRACE("snapshot at step " + std::to_string(step));
    const std::string g = h5.children("/snapshots")[k];
    EXPECT_EQ(steps[k], step);
    EXPECT_EQ(times[k], double(step) * m.dt);
    EXPECT_EQ(h5.attribute_integer("/snapshots/" + g, "step"), step);
    EXPECT_EQ(h5.dims("/snapshots/" + g + "/displacement"), (std::vector<hsize_t>{n, 2}));
    EXPECT_TRUE(same_bits(h5.read_doubles("/snapshots/" + g + "/displacement"), x.u));
    EXPECT_TRUE(same_bits(h5.read_doubles("/snapshots/" + g + "/velocity"), x.v));
    EXPECT_TRUE(same_bits(h5.read_doubles("/snapshots/" + g + "/damage"), x.phi));
    ++k;
  }
  // The last snapshot is the final state of the run.
  std::vector<double> final_u;
  for (std::int32_t i : m.lattice.canonical) final_u.insert(final_u.end(), {r.fields.ux[i], r.fields.uy[i]});
  EXPECT_TRUE(same_bits(h5.read_doubles("/snapshots/000003/displacement"), final_u));

  // The series: one entry per sample, the damage points the hook counted.
  const std::vector<double> t = h5.read_doubles("/series/t");
  EXPECT_EQ(t.size(), static_cast<std::size_t>(m.steps / m.sample_every + 1));
  EXPECT_EQ(h5.read_integers("/series/damage_points"), hook_damage_points);
  EXPECT_EQ(h5.read_integers("/series/broken_bonds").back(), static_cast<std::int64_t>(r.broken_bonds_final));

  // The sidecar lists the four snapshots; the image was written at its time only.
  const std::string xmf = read_text(dir / "fields.xmf");
  EXPECT_EQ(count_of(xmf, "<Time Value="), 4u);
  EXPECT_EQ(count_of(xmf, "TopologyType=\"Polyvertex\" NumberOfElements=\"" + std::to_string(n) + "\""), 4u);
  EXPECT_NE(xmf.find("fields.h5:/snapshots/000003/velocity"), std::string::npos);
  std::vector<std::string> images;
  for (const auto& e : fs::directory_iterator(dir / "images")) images.push_back(e.path().filename().string());
  EXPECT_EQ(images, (std::vector<std::string>{"damage-002.000us.png"}));
  fs::remove_all(dir);
}

TEST(FieldOutput, FileDoesNotDependOnTheStorageOrder) {
  const Scene s = with_fields(scenes::breaking_plate());
  std::vector<std::vector<double>> data[2];
  int which = 0;
  for (PointOrder order : {PointOrder::morton, PointOrder::row_major}) {
    Model m = build_model(s, order);
    const fs::path dir = fresh_dir("order");
    RunOptions opt;
    opt.out_dir = dir.string();
    opt.log = false;
    run_model(m, opt);
    const Hdf5File h5((dir / "fields.h5").string(), Hdf5File::Mode::read);
    data[which].push_back(h5.read_doubles("/points/xy"));
    for (const std::string& g : h5.children("/snapshots"))
      for (const char* f : {"displacement", "damage", "velocity"})
        data[which].push_back(h5.read_doubles("/snapshots/" + g + "/" + f));
    fs::remove_all(dir);
    ++which;
  }
  ASSERT_EQ(data[0].size(), 1u + 4u * 3u);
  ASSERT_EQ(data[1].size(), data[0].size());
  for (std::size_t k = 0; k < data[0].size(); ++k) EXPECT_TRUE(same_bits(data[0][k], data[1][k])) << "dataset " << k;
}

TEST(FieldOutput, AFailedRunKeepsItsSnapshotsAndSaysItIsPartial) {
  Scene s = scenes::breaking_plate();
  s.output.damage = true;
  s.output.snapshot_at = {0.0, 1e-6, 2e-6};
  Model m = build_model(s);
  const std::int32_t victim = m.lattice.find(5, 5);
  const fs::path dir = fresh_dir("failed");
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.log = false;
  auto poison = [&](double t, const Model&, const Fields& f) {
    if (std::abs(t - 1.5e-6) < 1e-12) const_cast<Fields&>(f).ux[victim] = NAN;
  };
  EXPECT_THROW(run_model(m, opt, poison), NumericalError);
  const Hdf5File h5((dir / "fields.h5").string(), Hdf5File::Mode::read);
  EXPECT_EQ(h5.attribute_integer("/", "complete"), 0);
  EXPECT_EQ(h5.attribute_string("/", "status"), "partial");
  EXPECT_NE(h5.attribute_string("/", "error").find("non-finite"), std::string::npos);
  EXPECT_EQ(h5.children("/snapshots"), (std::vector<std::string>{"000000", "000001"}));
  EXPECT_EQ(h5.read_doubles("/snapshots/000001/damage").size(), m.lattice.size());
  EXPECT_EQ(count_of(read_text(dir / "fields.xmf"), "<Time Value="), 2u);
  fs::remove_all(dir);
}

TEST(FieldOutput, ARunThatDiesLeavesEverySnapshotBeforeItReadable) {
  const fs::path dir = fresh_dir("killed");
  fs::create_directories(dir);
  const int status = std::system((std::string(ORTHOPD_CRASH_RUN) + " " + dir.string() + " 2>/dev/null").c_str());
  ASSERT_TRUE((WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) ||
              (WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGKILL))
      << "status " << status;
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));
  const Hdf5File h5((dir / "fields.h5").string(), Hdf5File::Mode::read);
  EXPECT_EQ(h5.attribute_integer("/", "complete"), 0);
  EXPECT_EQ(h5.attribute_string("/", "status"), "running");
  EXPECT_EQ(h5.attribute_integer("/", "snapshots"), 2);
  EXPECT_EQ(h5.children("/snapshots"), (std::vector<std::string>{"000000", "000001"}));
  const Model m = build_model(scenes::breaking_plate());
  const std::size_t n = m.lattice.size();
  for (const char* g : {"000000", "000001"}) {
    const std::vector<double> phi = h5.read_doubles(std::string("/snapshots/") + g + "/damage");
    ASSERT_EQ(phi.size(), n);
    for (double p : phi) ASSERT_TRUE(p >= 0 && p <= 1);
    EXPECT_EQ(h5.read_doubles(std::string("/snapshots/") + g + "/displacement").size(), 2 * n);
  }
  // The grips moved by v t at 1 us: the snapshot holds a moving plate, not zeros.
  const std::vector<double> u = h5.read_doubles("/snapshots/000001/displacement");
  double top = -1;
  for (std::size_t k = 0; k < n; ++k) top = std::max(top, u[2 * k + 1]);
  EXPECT_NEAR(top, 20.0 * 1e-6, 1e-9);
  EXPECT_EQ(h5.read_doubles("/series/t").size(), 11u);  // samples 0 .. 1 us, written with the snapshot
  EXPECT_EQ(count_of(read_text(dir / "fields.xmf"), "<Time Value="), 2u);
  fs::remove_all(dir);
}

TEST(FieldOutput, NothingAskedNothingWrittenAndNothingLeftFromBefore) {
  const fs::path dir = fresh_dir("nothing");
  fs::create_directories(dir / "images");
  for (const char* old : {"fields.h5", "fields.xmf", "images/damage-001.000us.png", run_folder_marker})
    std::ofstream(dir / old) << "old";  // an earlier run's folder
  std::ofstream(dir / "images" / "notes.txt") << "the user's";
  Model m = build_model(scenes::breaking_plate());
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.log = false;
  const RunResult r = run_model(m, opt);
  EXPECT_FALSE(fs::exists(dir / "fields.h5"));
  EXPECT_FALSE(fs::exists(dir / "fields.xmf"));
  EXPECT_FALSE(fs::exists(dir / "images" / "damage-001.000us.png"));
  EXPECT_TRUE(fs::exists(dir / "images" / "notes.txt"));  // not ours: kept
  EXPECT_TRUE(fs::exists(dir / "metrics.json"));
  fs::remove_all(dir);
}
