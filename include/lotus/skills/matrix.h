// Dense matrices of the skills room: one row per item (frame or segment), as the feature arrays
// of datasets are laid out, so a data::ArrayF32 maps onto a RowMatrixF without copying.
#pragma once

#include <Eigen/Dense>

#include "lotus/data/array.h"

namespace lotus::skills {

using RowMatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixD = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A (rows x dim) view of a 2-D float array.
inline Eigen::Map<const RowMatrixF> as_matrix(const data::ArrayF32& a) {
  return Eigen::Map<const RowMatrixF>(a.data.data(), a.rows(), a.row_size());
}

}  // namespace lotus::skills
