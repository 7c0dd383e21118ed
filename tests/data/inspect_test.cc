// `lotus inspect` on good files and on one broken file per bad-input class. Each broken file is
// built by the test itself; each must give a message naming file, demo and key, exit 1, and no
// HDF5 library stack dump.
#include "lotus/data/inspect.h"

#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "dataset_fixtures.h"
#include "lotus/core/error.h"
#include "lotus/data/dataset.h"
#include "support/test_support.h"

namespace lotus::data {
namespace {
namespace fx = test_fixtures;
namespace fs = std::filesystem;

// Replaces dataset `name` of `file` by one of the given shape and type filled with `value`.
void replace(const fs::path& file, const std::string& name, const std::vector<hsize_t>& dims, const H5::PredType& type,
             double value) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  if (f.nameExists(name)) H5Ldelete(f.getId(), name.c_str(), H5P_DEFAULT);
  H5::DataSpace sp(static_cast<int>(dims.size()), dims.data());
  H5::DataSet ds = f.createDataSet(name, type, sp);
  size_t n = 1;
  for (auto d : dims) n *= d;
  std::vector<double> v(n, value);
  ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
}

void remove(const fs::path& file, const std::string& name) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  H5Ldelete(f.getId(), name.c_str(), H5P_DEFAULT);
}

struct Broken {
  test::TempDir dir;
  fs::path path = dir / "task_demo.hdf5";
  Broken() { fx::write_file(path); }  // demos of 12, 13, 14 frames
  test::CommandResult inspect() const { return test::run_lotus({"inspect", path.string()}); }
};

void expect_problem(const test::CommandResult& r, const std::string& message) {
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find(message), std::string::npos) << "expected: " << message << "\nstdout:\n" << r.out;
  EXPECT_EQ(r.err.find("HDF5-DIAG"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("problems found"), std::string::npos) << r.err;
}

TEST(Inspect, GoodFile) {
  test::TempDir dir;
  fx::write_file(dir / "task_demo.hdf5", 3, 16);
  auto r = test::run_lotus({"inspect", (dir / "task_demo.hdf5").string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* s : {"open_the_middle_drawer_of_the_cabinet", "\"open the middle drawer of the cabinet\"",
                        "length min/median/max 12/13/14", "total 39 frames", "obs/agentview_rgb", "(T, 16, 16, 3)",
                        "uint8", "obs/ee_states", "float64", "lotus_primitive_ids", "problems     none"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
}

TEST(Inspect, JsonOutput) {
  test::TempDir dir;
  fx::write_file(dir / "a_demo.hdf5");
  fx::write_file(dir / "b_demo.hdf5", 2);
  auto r = test::run_lotus({"inspect", "--json", dir.path().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = config::Json::parse(r.out);
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[1]["num_demos"], 2);
  EXPECT_EQ(j[0]["keys"]["actions"]["shape"], config::Json::parse(R"(["T", 7])"));
  EXPECT_EQ(j[0]["keys"]["obs/eye_in_hand_rgb"]["dtype"], "uint8");
  EXPECT_TRUE(j[0]["ok"].get<bool>());
  EXPECT_EQ(j[0]["action_min"].size(), 7u);
}

TEST(Inspect, MissingDataGroup) {
  test::TempDir dir;
  auto path = dir / "x.hdf5";
  {
    H5::H5File f(path.string(), H5F_ACC_TRUNC);
    f.createGroup("something");
  }
  expect_problem(test::run_lotus({"inspect", path.string()}), path.string() + ": data: missing /data group");
}

TEST(Inspect, MissingKey) {
  Broken b;
  remove(b.path, "data/demo_1/actions");
  expect_problem(b.inspect(), b.path.string() + ": data/demo_1/actions: missing");
  Broken c;
  remove(c.path, "data/demo_2/obs/agentview_rgb");
  expect_problem(c.inspect(), c.path.string() + ": data/demo_2/obs/agentview_rgb: missing");
}

TEST(Inspect, MissingObsGroup) {
  Broken b;
  remove(b.path, "data/demo_0/obs");
  expect_problem(b.inspect(), b.path.string() + ": data/demo_0/obs: missing obs group");
}

TEST(Inspect, WrongShape) {
  Broken b;
  replace(b.path, "data/demo_1/actions", {13, 6}, H5::PredType::IEEE_F64LE, 0.0);
  expect_problem(b.inspect(), b.path.string() + ": data/demo_1/actions: expected shape (T, 7), found (13, 6)");
  Broken c;
  replace(c.path, "data/demo_0/obs/gripper_states", {12, 2, 1}, H5::PredType::IEEE_F64LE, 0.0);
  expect_problem(c.inspect(),
                 c.path.string() + ": data/demo_0/obs/gripper_states: expected rank 2, found shape (12, 2, 1)");
}

TEST(Inspect, WrongDtype) {
  Broken b;
  replace(b.path, "data/demo_0/obs/eye_in_hand_rgb", {12, 8, 8, 3}, H5::PredType::IEEE_F32LE, 0.5);
  expect_problem(b.inspect(),
                 b.path.string() + ": data/demo_0/obs/eye_in_hand_rgb: expected uint8 images, found float32");
  Broken c;
  replace(c.path, "data/demo_0/obs/ee_pos", {12, 3}, H5::PredType::STD_U8LE, 1);
  expect_problem(c.inspect(), c.path.string() + ": data/demo_0/obs/ee_pos: expected floating-point data, found uint8");
}

TEST(Inspect, LengthMismatch) {
  Broken b;
  replace(b.path, "data/demo_2/obs/ee_pos", {13, 3}, H5::PredType::IEEE_F64LE, 0.0);
  expect_problem(b.inspect(), b.path.string() + ": data/demo_2/obs/ee_pos: length 13 does not match actions length 14");
}

TEST(Inspect, NanAndInf) {
  Broken b;
  replace(b.path, "data/demo_1/obs/joint_states", {13, 4}, H5::PredType::IEEE_F64LE, NAN);
  expect_problem(b.inspect(), b.path.string() + ": data/demo_1/obs/joint_states: 52 NaN/Inf values");
  Broken c;
  replace(c.path, "data/demo_0/actions", {12, 7}, H5::PredType::IEEE_F64LE, INFINITY);
  expect_problem(c.inspect(), c.path.string() + ": data/demo_0/actions: 84 NaN/Inf values");
}

TEST(Inspect, ActionsOutOfRange) {
  Broken b;
  replace(b.path, "data/demo_0/actions", {12, 7}, H5::PredType::IEEE_F64LE, 1.5);
  expect_problem(b.inspect(), b.path.string() + ": data/demo_0/actions: actions outside [-1, 1]");
}

TEST(Inspect, KeyMissingFromALaterDemo) {
  // The summary lists the first demo's keys; a key that only some demos hold is a problem.
  Broken b;
  remove(b.path, "data/demo_1/obs/ee_pos");
  expect_problem(b.inspect(), b.path.string() + ": data/demo_1/obs/ee_pos: missing (demo_0 has it)");
  Broken c;
  replace(c.path, "data/demo_2/obs/extra", {14, 2}, H5::PredType::IEEE_F64LE, 0.0);
  expect_problem(c.inspect(), c.path.string() + ": data/demo_2/obs/extra: not in demo_0");
}

// Declares `dims` for `name` in a chunked dataset whose chunks are never written: a few hundred
// bytes in the file, however large the declared shape.
void declare_only(const fs::path& file, const std::string& name, const std::vector<hsize_t>& dims) {
  H5::H5File f(file.string(), H5F_ACC_RDWR);
  if (f.nameExists(name)) H5Ldelete(f.getId(), name.c_str(), H5P_DEFAULT);
  H5::DataSpace sp(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList plist;
  std::vector<hsize_t> chunk(dims.size(), 1);
  chunk.back() = dims.back();
  plist.setChunk(static_cast<int>(chunk.size()), chunk.data());
  f.createDataSet(name, H5::PredType::IEEE_F64LE, sp, plist);
}

TEST(Inspect, DeclaredSizesAreBoundedBeforeAllocating) {
  Broken b;
  declare_only(b.path, "data/demo_1/actions", {hsize_t{1} << 24, 7});  // 940 MB declared, nothing stored
  EXPECT_LT(fs::file_size(b.path), 1u << 20);
  auto r = b.inspect();
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(
      r.out.find(b.path.string() + ": data/demo_1/actions: declares 939.5 MB of data but the file stores 0 bytes"),
      std::string::npos)
      << r.out;
  Broken c;
  declare_only(c.path, "data/demo_1/actions", {hsize_t{1} << 40, 7});  // more than any read may take
  r = c.inspect();
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find(c.path.string() + ": data/demo_1/actions: declares 7696581394432 elements"), std::string::npos)
      << r.out;
  EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
  // The reader refuses likewise, naming file, demo and key.
  try {
    DatasetReader(c.path).read_actions(1);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(c.path.string() + ": data/demo_1/actions: declares"), std::string::npos)
        << e.what();
  }
}

TEST(Inspect, ActionsOfTheWrongWidthAreRefusedByTheReader) {
  // train-skills read (T, 1) actions as T x 7 and ran past the buffer; the reader refuses them.
  Broken b;
  replace(b.path, "data/demo_1/actions", {13, 1}, H5::PredType::IEEE_F64LE, 0.0);
  DatasetReader r(b.path);
  for (int read = 0; read < 2; ++read) {
    try {
      if (read == 0)
        r.read_actions(1);
      else
        r.read_demo(1);
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(b.path.string() +
                                           ": data/demo_1/actions: expected shape (T, 7) with T >= 1, found (13, 1)"),
                std::string::npos)
          << e.what();
    }
  }
  Broken c;
  replace(c.path, "data/demo_0/obs/joint_states", {11, 4}, H5::PredType::IEEE_F64LE, 0.0);  // demo_0 has 12 frames
  try {
    DatasetReader(c.path).read_lowdim(0, "joint_states");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("data/demo_0/obs/joint_states: 11 rows, but actions has 12"),
              std::string::npos)
        << e.what();
  }
}

TEST(Inspect, TruncatedFile) {
  Broken b;
  auto size = fs::file_size(b.path);
  fs::resize_file(b.path, size / 2);
  auto r = b.inspect();
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find(b.path.string() + ": "), std::string::npos) << r.out;
  EXPECT_TRUE(r.out.find("truncated or corrupted") != std::string::npos ||
              r.out.find("not an HDF5 file") != std::string::npos)
      << r.out;
  EXPECT_EQ(r.err.find("HDF5-DIAG"), std::string::npos) << r.err;
}

TEST(Inspect, NotHdf5) {
  test::TempDir dir;
  auto path = dir / "notes.hdf5";
  std::ofstream(path) << "this is not a dataset\n";
  expect_problem(test::run_lotus({"inspect", path.string()}), path.string() + ": not an HDF5 file");
  auto r = test::run_lotus({"inspect", (dir / "nope.hdf5").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nope.hdf5: no such file or folder"), std::string::npos) << r.err;
}

// A file we write must look like LIBERO's to h5py: same keys, shapes and dtypes.
TEST(Inspect, ReadableByH5py) {
  auto probe = test::run_shell("/usr/bin/python3 -c 'import h5py'");
  if (probe.exit_code != 0) GTEST_SKIP() << "python3-h5py not installed (scripts/bootstrap --test installs it)";
  test::TempDir dir;
  auto path = dir / "task_demo.hdf5";
  fx::write_file(path, 2, 16);
  std::string script = R"PY(
import h5py, json, sys
f = h5py.File(sys.argv[1], "r")
d = f["data"]
out = {"attrs": {k: (v if isinstance(v, str) else int(v)) for k, v in d.attrs.items()}, "demos": sorted(d.keys())}
g = d["demo_0"]
out["num_samples"] = int(g.attrs["num_samples"])
out["keys"] = {}
def visit(name, obj):
    if isinstance(obj, h5py.Dataset):
        out["keys"][name] = [list(obj.shape), str(obj.dtype), obj.compression]
g.visititems(visit)
out["language"] = json.loads(d.attrs["problem_info"])["language_instruction"]
print(json.dumps(out))
)PY";
  std::ofstream(dir / "read.py") << script;
  auto r = test::run_shell("/usr/bin/python3 " + (dir / "read.py").string() + " " + path.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = config::Json::parse(r.out);
  EXPECT_EQ(j["demos"], config::Json::parse(R"(["demo_0", "demo_1"])"));
  EXPECT_EQ(j["attrs"]["num_demos"], 2);
  EXPECT_EQ(j["attrs"]["total"], 25);
  EXPECT_EQ(j["attrs"]["macros_image_convention"], "opengl");
  EXPECT_EQ(j["language"], "open the middle drawer of the cabinet");
  EXPECT_EQ(j["num_samples"], 12);
  auto k = j["keys"];
  EXPECT_EQ(k["actions"], config::Json::parse(R"([[12, 7], "float64", null])"));
  EXPECT_EQ(k["states"][1], "float64");
  EXPECT_EQ(k["robot_states"], config::Json::parse(R"([[12, 9], "float64", null])"));
  EXPECT_EQ(k["rewards"], config::Json::parse(R"([[12], "uint8", null])"));
  EXPECT_EQ(k["dones"], config::Json::parse(R"([[12], "uint8", null])"));
  EXPECT_EQ(k["obs/agentview_rgb"], config::Json::parse(R"([[12, 16, 16, 3], "uint8", "gzip"])"));
  EXPECT_EQ(k["obs/eye_in_hand_rgb"], config::Json::parse(R"([[12, 16, 16, 3], "uint8", "gzip"])"));
  EXPECT_EQ(k["obs/gripper_states"], config::Json::parse(R"([[12, 2], "float64", null])"));
  EXPECT_EQ(k["obs/ee_pos"], config::Json::parse(R"([[12, 3], "float64", null])"));
  EXPECT_EQ(k["obs/ee_ori"], config::Json::parse(R"([[12, 3], "float64", null])"));
  EXPECT_EQ(k["obs/ee_states"], config::Json::parse(R"([[12, 6], "float64", null])"));
  EXPECT_EQ(k["obs/joint_states"][1], "float64");
  EXPECT_EQ(k["lotus_primitive_ids"], config::Json::parse(R"([[12], "int32", null])"));
}

}  // namespace
}  // namespace lotus::data
