// For the skill library tests and fuzz/fuzz_skill_library: a small valid library, and a library
// file written from its parts as a crafted or damaged file would hold them (any metadata text, any
// segment features or only a declared shape, and a checksum that matches, so that
// SkillLibrary::load gets past the checksum to the content).
#pragma once

#include <H5Cpp.h>

#include <filesystem>
#include <string>

#include "lotus/data/hdf5_memory.h"
#include "lotus/skills/skill_library.h"

namespace lotus::skills::test_fixtures {

// A small valid library: skills 0 and 1 of stage 0 on task t0 (demos 0 and 3), skill 2 of stage 1
// on task t1 (demo 5, which reuses skill 0).
inline SkillLibrary small_library() {
  SkillLibrary lib({"tabletop-goal", "builtin-v1", 4, skills::SegmentFeature::global_pooling});
  lib.add_skill(0, "t0");
  lib.add_skill(0, "t0");
  RowMatrixF f(3, 4);
  f << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12;
  lib.add_task({"t0", 0, {0, 3}, {30, 20}}, {{"t0", 0, 0, 10, 0}, {"t0", 0, 10, 30, 1}, {"t0", 3, 0, 20, 1}}, f);
  lib.add_skill(1, "t1");
  RowMatrixF g(2, 4);
  g << 0, 1, 0, 1, 2, 2, 2, 2;
  lib.add_task({"t1", 1, {5}, {25}}, {{"t1", 5, 0, 15, 2}, {"t1", 5, 15, 25, 0}}, g);
  lib.add_stage_note({{"stage", 0}});
  return lib;
}

// `declared_rows` > 0: segment_features is declared (declared_rows, features.cols()) and chunked,
// with nothing written (a small file claiming a huge array); the checksum is then the one of
// `features`.
inline void write_library_file(const std::filesystem::path& path, const std::string& metadata,
                               const RowMatrixF& features, hsize_t declared_rows = 0) {
  data::write_hdf5_atomic(path, "a test skill library", [&](H5::H5File& f) {
    H5::StrType str(H5::PredType::C_S1, H5T_VARIABLE);
    f.createAttribute("format", str, H5::DataSpace(H5S_SCALAR)).write(str, std::string("lotus-skill-library"));
    const int version = 1;
    f.createAttribute("version", H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR))
        .write(H5::PredType::NATIVE_INT, &version);
    f.createAttribute("checksum", str, H5::DataSpace(H5S_SCALAR)).write(str, library_checksum(metadata, features));
    hsize_t mdims[1] = {metadata.size()};
    H5::DataSet m = f.createDataSet("metadata", H5::PredType::NATIVE_UINT8, H5::DataSpace(1, mdims));
    if (!metadata.empty()) m.write(metadata.data(), H5::PredType::NATIVE_UINT8);
    const hsize_t cols = static_cast<hsize_t>(features.cols());
    if (declared_rows > 0) {
      hsize_t dims[2] = {declared_rows, cols}, chunk[2] = {1, cols > 0 ? cols : 1};
      H5::DSetCreatPropList plist;
      plist.setChunk(2, chunk);
      f.createDataSet("segment_features", H5::PredType::NATIVE_FLOAT, H5::DataSpace(2, dims), plist);
    } else {
      hsize_t dims[2] = {static_cast<hsize_t>(features.rows()), cols};
      H5::DataSet d = f.createDataSet("segment_features", H5::PredType::NATIVE_FLOAT, H5::DataSpace(2, dims));
      if (features.size() > 0) d.write(features.data(), H5::PredType::NATIVE_FLOAT);
    }
  });
}

}  // namespace lotus::skills::test_fixtures
