#include "lotus/skills/feature_matrix.h"

#include <H5Cpp.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/strings.h"
#include "lotus/data/hdf5_lock.h"

namespace lotus::skills {
namespace {

void check_finite(const RowMatrixF& m, const std::string& where) {
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      if (!std::isfinite(m(i, j)))
        throw Error(strings::format("%s: row %lld, column %lld is %s", where.c_str(), (long long)i, (long long)j,
                                    std::isnan(m(i, j)) ? "NaN" : "infinite"));
}

RowMatrixF read_csv(const std::string& where, const std::string& text) {
  std::vector<std::vector<float>> rows;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::string t = strings::trim(line);
    if (t.empty() || t[0] == '#') continue;
    for (char& c : t)
      if (c == ',' || c == ';' || c == '\t') c = ' ';
    std::istringstream ls(t);
    std::vector<float> row;
    std::string tok;
    bool numeric = true;
    while (ls >> tok) {
      char* end = nullptr;
      float v = std::strtof(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0') {
        numeric = false;
        break;
      }
      row.push_back(v);
    }
    if (!numeric) {
      if (rows.empty()) continue;  // a header line
      throw Error(strings::format("%s: line %d: '%s' is not a number", where.c_str(), lineno, tok.c_str()));
    }
    if (!rows.empty() && row.size() != rows[0].size())
      throw Error(strings::format("%s: line %d has %zu values, the first row %zu", where.c_str(), lineno, row.size(),
                                  rows[0].size()));
    rows.push_back(std::move(row));
  }
  if (rows.empty() || rows[0].empty()) throw Error(where + ": no numeric rows");
  RowMatrixF m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < rows[i].size(); ++j) m(Eigen::Index(i), Eigen::Index(j)) = rows[i][j];
  return m;
}

RowMatrixF read_npy(const std::string& where, const std::string& bytes) {
  if (bytes.size() < 10 || std::memcmp(bytes.data(), "\x93NUMPY", 6) != 0) throw Error(where + ": not a .npy file");
  const int major = static_cast<unsigned char>(bytes[6]);
  size_t header_len, offset;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    offset = 10;
  } else {
    if (bytes.size() < 12) throw Error(where + ": truncated .npy header");
    header_len = 0;
    for (int i = 0; i < 4; ++i) header_len |= size_t(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
    offset = 12;
  }
  if (bytes.size() < offset + header_len) throw Error(where + ": truncated .npy header");
  const std::string h = bytes.substr(offset, header_len);
  auto field = [&](const std::string& key) {
    auto p = h.find("'" + key + "'");
    if (p == std::string::npos) throw Error(where + ": .npy header lacks '" + key + "'");
    p = h.find(':', p);
    return p + 1;
  };
  size_t p = h.find('\'', field("descr"));
  std::string descr = h.substr(p + 1, h.find('\'', p + 1) - p - 1);
  bool fortran = h.find("True", field("fortran_order")) < h.find(',', field("fortran_order"));
  size_t s0 = h.find('(', field("shape")), s1 = h.find(')', s0);
  std::vector<int64_t> shape;
  for (auto& part : strings::split(h.substr(s0 + 1, s1 - s0 - 1), ','))
    if (!strings::trim(part).empty()) shape.push_back(std::stoll(strings::trim(part)));
  if (shape.empty() || shape.size() > 2) throw Error(where + ": .npy arrays must be 1-D or 2-D");
  const int64_t rows = shape[0], cols = shape.size() == 2 ? shape[1] : 1;
  size_t width;
  if (descr == "<f4" || descr == "<i4")
    width = 4;
  else if (descr == "<f8" || descr == "<i8")
    width = 8;
  else
    throw Error(where + ": .npy dtype '" + descr + "' is not supported (use float32/float64/int32/int64)");
  const size_t data = offset + header_len;
  if (bytes.size() < data + size_t(rows * cols) * width) throw Error(where + ": truncated .npy data");
  RowMatrixF m(rows, cols);
  for (int64_t k = 0; k < rows * cols; ++k) {
    const char* q = bytes.data() + data + size_t(k) * width;
    double v;
    if (descr == "<f4") {
      float f;
      std::memcpy(&f, q, 4);
      v = f;
    } else if (descr == "<f8") {
      std::memcpy(&v, q, 8);
    } else if (descr == "<i4") {
      int32_t i;
      std::memcpy(&i, q, 4);
      v = i;
    } else {
      int64_t i;
      std::memcpy(&i, q, 8);
      v = double(i);
    }
    const int64_t r = fortran ? k % rows : k / cols, c = fortran ? k / rows : k % cols;
    m(r, c) = float(v);
  }
  return m;
}

RowMatrixF read_h5(const std::string& where, std::string name) {
  try {
    auto hdf5 = data::hdf5_lock();  // HDF5 is entered by one thread at a time
    H5::Exception::dontPrint();
    if (!H5::H5File::isHdf5(where)) throw Error(where + ": not an HDF5 file");
    H5::H5File f(where, H5F_ACC_RDONLY);
    if (name.empty()) {
      std::vector<std::string> two_d;
      for (hsize_t i = 0; i < f.getNumObjs(); ++i) {
        std::string n = f.getObjnameByIdx(i);
        if (f.childObjType(n) == H5O_TYPE_DATASET && f.openDataSet(n).getSpace().getSimpleExtentNdims() == 2)
          two_d.push_back(n);
      }
      if (two_d.size() == 1)
        name = two_d[0];
      else if (f.nameExists("features"))
        name = "features";
      else
        throw Error(where +
                    ": name the dataset to cluster with --dataset (2-D datasets: " + strings::join(two_d, ", ") + ")");
    }
    if (!f.nameExists(name)) throw Error(where + ": has no dataset '" + name + "'");
    H5::DataSet d = f.openDataSet(name);
    H5::DataSpace s = d.getSpace();
    if (s.getSimpleExtentNdims() != 2) throw Error(where + ": dataset '" + name + "' is not 2-D");
    hsize_t dims[2];
    s.getSimpleExtentDims(dims);
    RowMatrixF m(static_cast<Eigen::Index>(dims[0]), static_cast<Eigen::Index>(dims[1]));
    if (m.size() > 0) d.read(m.data(), H5::PredType::NATIVE_FLOAT);
    return m;
  } catch (const H5::Exception& e) {
    throw Error(where + ": cannot read the HDF5 matrix: " + e.getDetailMsg());
  }
}

}  // namespace

RowMatrixF read_feature_matrix(const std::filesystem::path& path, const std::string& dataset) {
  const std::string where = path.string();
  if (!std::filesystem::exists(path)) throw Error(where + ": no such file");
  const std::string ext = path.extension().string();
  RowMatrixF m;
  if (ext == ".csv" || ext == ".txt" || ext == ".tsv")
    m = read_csv(where, files::read_text(path));
  else if (ext == ".npy")
    m = read_npy(where, files::read_text(path));
  else if (ext == ".h5" || ext == ".hdf5")
    m = read_h5(where, dataset);
  else
    throw Error(where + ": unknown matrix format '" + ext + "' (use .csv, .npy or .h5)");
  if (m.rows() == 0 || m.cols() == 0) throw Error(where + ": the matrix is empty");
  check_finite(m, where);
  return m;
}

}  // namespace lotus::skills
