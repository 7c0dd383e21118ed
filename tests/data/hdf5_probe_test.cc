// A corrupt variable-length string reference must become an error naming the file, not a
// segfault inside libhdf5 (issue 15: one changed byte of a generated dataset crashed inspect,
// discover and train-skills in H5HG_read).
#include "lotus/data/hdf5_probe.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "dataset_fixtures.h"
#include "lotus/core/error.h"
#include "lotus/data/dataset.h"
#include "lotus/data/inspect.h"
#include "support/test_support.h"

namespace lotus::data {
namespace {
namespace fx = test_fixtures;

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Sets the high byte of the global-heap object index of every variable-length string reference
// in the file to 0x76 (the mutation: index 2 became 0x76000002). A reference on disk is
// length (4 bytes), collection address (8), index (4); collections start with "GCOL".
int corrupt_heap_indices(const std::filesystem::path& p) {
  std::string b = read_bytes(p);
  std::vector<uint64_t> collections;
  for (size_t i = b.find("GCOL"); i != std::string::npos; i = b.find("GCOL", i + 1)) collections.push_back(i);
  int n = 0;
  for (uint64_t addr : collections) {
    char pat[8];
    std::memcpy(pat, &addr, 8);  // little-endian, as HDF5 stores addresses
    for (size_t i = b.find(std::string(pat, 8)); i != std::string::npos; i = b.find(std::string(pat, 8), i + 1)) {
      if (i < 4 || i + 12 > b.size()) continue;
      b[i + 11] = static_cast<char>(0x76);
      ++n;
    }
  }
  std::ofstream(p, std::ios::binary | std::ios::trunc) << b;
  return n;
}

TEST(Hdf5Probe, GoodFilePassesAndIsRemembered) {
  test::TempDir dir;
  fx::write_file(dir / "ok.hdf5");
  EXPECT_NO_THROW(probe_hdf5_file(dir / "ok.hdf5"));
  EXPECT_NO_THROW(probe_hdf5_file(dir / "ok.hdf5"));
  EXPECT_NO_THROW(DatasetReader(dir / "ok.hdf5"));
}

TEST(Hdf5Probe, CorruptHeapIndexIsAnErrorNotACrash) {
  test::TempDir dir;
  const auto p = dir / "bad.hdf5";
  fx::write_file(p);
  ASSERT_GT(corrupt_heap_indices(p), 0);
  try {
    probe_hdf5_file(p);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ": corrupt HDF5 file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(DatasetReader{p}, Error);
  auto report = validate(p);
  ASSERT_FALSE(report.problems.empty());
  EXPECT_NE(report.problems[0].str().find("corrupt HDF5 file"), std::string::npos) << report.problems[0].str();
}

TEST(Hdf5Probe, InspectOfTheCorruptFileExitsWithOneLine) {
  test::TempDir dir;
  const auto p = dir / "bad.hdf5";
  fx::write_file(p);
  ASSERT_GT(corrupt_heap_indices(p), 0);
  auto r = test::run_lotus({"inspect", p.string()});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE((r.out + r.err).find("corrupt HDF5 file"), std::string::npos) << r.out << r.err;
}

// Found by fuzz/fuzz_dataset: demo_1's agentview chunk index claims 1.6 GB stored in a 57 KB file,
// and libhdf5 allocated that much to read it. The reader refuses before reading.
TEST(Hdf5Fuzz, AChunkLargerThanTheFileIsRefused) {
  const std::filesystem::path p = std::filesystem::path(LOTUS_SOURCE_DIR) / "tests/data/files/fuzz-oom-chunk-size.hdf5";
  DatasetReader r(p);
  try {
    r.read_demo(1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("data/demo_1/obs/agentview_rgb: the file says it stores 1634992893 bytes"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(r.read_demo(0));
}

// Found by fuzz/fuzz_dataset: inputs on which libhdf5 overlaps a memcpy, overflows a heap buffer
// (ASan) or loops forever while reading attributes. All of it happens in the attribute-reading
// child; inspect reports the file as corrupt and exits 1.
TEST(Hdf5Fuzz, LibraryFaultsAndHangsInTheAttributeReaderAreReportedAsCorrupt) {
  // fuzz-probe-8gib-object-header.hdf5: an object header that makes libhdf5 ask for 8 GiB (in the
  // child, whose address space is bounded).
  for (const char* name : {"fuzz-attr-convert-overlap.hdf5", "fuzz-attr-iterate-overflow.hdf5", "fuzz-probe-hang.hdf5",
                           "fuzz-probe-8gib-object-header.hdf5"}) {
    const auto p = std::filesystem::path(LOTUS_SOURCE_DIR) / "tests/data/files" / name;
    auto r = test::run_lotus({"inspect", p.string()});
    EXPECT_EQ(r.exit_code, 1) << name << "\n" << r.out << r.err;
    EXPECT_NE(r.out.find(p.string() + ": corrupt HDF5 file"), std::string::npos) << name << "\n" << r.out;
  }
}

}  // namespace
}  // namespace lotus::data
