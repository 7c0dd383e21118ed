// Writes a skill library file from its parts, as a crafted or damaged file would hold them: any
// metadata text, any segment features (or only a declared shape), and a checksum that matches, so
// that SkillLibrary::load gets past the checksum to the content. For the tests and
// fuzz/fuzz_skill_library.
#pragma once

#include <H5Cpp.h>

#include <filesystem>
#include <string>

#include "lotus/data/hdf5_memory.h"
#include "lotus/skills/skill_library.h"

namespace lotus::skills::test_fixtures {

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
