// The HDF5 wrapper: what it writes reads back (through the same C API) bit for bit,
// attributes can be replaced by another type, and failures are IoErrors that name the
// file, the object and HDF5's reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "orthopd/output/hdf5_file.hpp"
#include "orthopd/support/errors.hpp"

using namespace orthopd;
namespace fs = std::filesystem;

namespace {

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() / ("orthopd-h5-" + name + "-" + std::to_string(::getpid()) + ".h5");
}

}  // namespace

TEST(Hdf5File, DatasetsAndAttributesReadBackExactly) {
  const fs::path path = temp_file("roundtrip");
  const std::vector<double> xy = {0.0, -0.0, 1e-300, std::numeric_limits<double>::denorm_min(), 3.5, -2.25};
  const std::vector<std::int32_t> ids = {7, -1, 2147483647};
  {
    Hdf5File h5(path.string(), Hdf5File::Mode::create);
    h5.create_group("/a");
    h5.create_group("/a/b");
    h5.write("/a/xy", xy, {3, 2});
    h5.write("/a/b/packed", xy, {6}, true);  // chunked + deflate
    h5.write("/ids", ids, {3});
    h5.create_growing("/series", false);
    h5.append("/series", std::vector<double>{1, 2});
    h5.append("/series", std::vector<double>{3});
    h5.create_growing("/counts", true);
    h5.append("/counts", std::vector<std::int64_t>{-5, 1LL << 40});
    h5.set_attribute("/", "name", "plate \"A\" \xc2\xb5s");  // UTF-8 kept
    h5.set_attribute("/", "complete", std::int64_t{0});
    h5.set_attribute("/", "complete", std::int64_t{1});  // overwritten
    h5.set_attribute("/a/xy", "units", "m");
    h5.set_attribute("/a", "dx", 2e-4);
    h5.set_attribute("/a", "dx", "now a string");  // another type replaces it
    h5.set_attribute("/a", "times", std::vector<double>{1e-6, 2e-6});
    h5.set_attribute("/a", "none", std::vector<double>{});
    h5.flush();
  }
  const Hdf5File h5(path.string(), Hdf5File::Mode::read);
  EXPECT_EQ(h5.dims("/a/xy"), (std::vector<hsize_t>{3, 2}));
  const std::vector<double> back = h5.read_doubles("/a/xy");
  ASSERT_EQ(back.size(), xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back[i]), std::bit_cast<std::uint64_t>(xy[i]));
  EXPECT_EQ(h5.read_doubles("/a/b/packed"), xy);
  EXPECT_EQ(h5.read_integers("/ids"), (std::vector<std::int64_t>{7, -1, 2147483647}));
  EXPECT_EQ(h5.read_doubles("/series"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(h5.read_integers("/counts"), (std::vector<std::int64_t>{-5, 1LL << 40}));
  EXPECT_EQ(h5.attribute_string("/", "name"), "plate \"A\" \xc2\xb5s");
  EXPECT_EQ(h5.attribute_integer("/", "complete"), 1);
  EXPECT_EQ(h5.attribute_string("/a/xy", "units"), "m");
  EXPECT_EQ(h5.attribute_string("/a", "dx"), "now a string");
  EXPECT_TRUE(h5.has_attribute("/a", "times"));
  EXPECT_FALSE(h5.has_attribute("/a", "missing"));
  EXPECT_TRUE(h5.exists("/a/b/packed"));
  EXPECT_FALSE(h5.exists("/a/c/d"));  // a missing parent is not an error
  EXPECT_EQ(h5.children("/a"), (std::vector<std::string>{"b", "xy"}));
  fs::remove(path);
}

TEST(Hdf5File, FailuresNameTheFileTheObjectAndTheReason) {
  const fs::path dir = fs::temp_directory_path() / ("orthopd-h5-missing-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  try {
    Hdf5File((dir / "fields.h5").string(), Hdf5File::Mode::create);
    FAIL() << "created a file in a missing folder";
  } catch (const IoError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg, "cannot create '" + (dir / "fields.h5").string() + "': No such file or directory");
  }
  const fs::path path = temp_file("errors");
  Hdf5File h5(path.string(), Hdf5File::Mode::create);
  try {
    h5.read_doubles("/nothing");
    FAIL() << "read a missing dataset";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("open dataset /nothing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(h5.write("/x", std::vector<double>{1, 2, 3}, {2, 2}), IoError);  // dims do not match the data
  h5.create_group("/g");
  EXPECT_THROW(h5.create_group("/g"), IoError);  // exists already
  // Not a HDF5 file at all.
  const fs::path text = temp_file("text");
  std::ofstream(text) << "not hdf5";
  EXPECT_THROW(Hdf5File(text.string(), Hdf5File::Mode::read), IoError);
  fs::remove(path);
  fs::remove(text);
}
