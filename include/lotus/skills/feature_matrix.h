// Plain feature matrices for `lotus cluster`: CSV (one row per line, comma or whitespace
// separated, an optional non-numeric header line), NumPy .npy (little-endian f4/f8/i4/i8, 1-D or
// 2-D, C or Fortran order) and HDF5 (a 2-D numeric dataset).
#pragma once

#include <filesystem>
#include <string>

#include "lotus/skills/matrix.h"

namespace lotus::skills {

// Reads the matrix; `dataset` names the HDF5 dataset (default: the only 2-D dataset at the root,
// or "features"). Errors name the file and, for bad values, the row and column.
RowMatrixF read_feature_matrix(const std::filesystem::path& path, const std::string& dataset = "");

}  // namespace lotus::skills
