// Internal helpers over the HDF5 C++ API: typed reads with conversion, string attributes, shape
// queries, and turning HDF5 exceptions into lotus::Error messages naming file and key.
#pragma once

#include <H5Cpp.h>

#include <string>
#include <vector>

#include "lotus/data/array.h"
#include "lotus/data/hdf5_lock.h"
#include "lotus/data/hdf5_probe.h"

namespace lotus::data::h5 {

// HDF5's automatic error printing is per thread in the thread-safe build: call this on entry of
// every public function that touches HDF5 so no library stack dump reaches stderr.
void quiet();

// Held by every public entry point of the data room: the process-wide HDF5 lock, plus quiet().
struct Guard {
  Guard() : lock(hdf5_lock()) { quiet(); }
  std::unique_lock<std::recursive_mutex> lock;
};

std::vector<int64_t> shape_of(const H5::DataSet& ds);
// "uint8", "float64", "int32", ... of a dataset's stored type.
std::string dtype_name(const H5::DataSet& ds);
bool is_float(const H5::DataSet& ds);
bool is_uint8(const H5::DataSet& ds);
bool is_integer(const H5::DataSet& ds);

// check_read_size, kMaxReadBytes and kMaxCompression are public (lotus/data/hdf5_probe.h): the
// skill library and the feature cache bound their reads with them too.
using data::check_read_size;
using data::kMaxCompression;
using data::kMaxReadBytes;

// Whole-dataset reads, converting to the requested memory type.
ArrayF64 read_f64(const H5::DataSet& ds);
ArrayF32 read_f32(const H5::DataSet& ds);
ArrayU8 read_u8(const H5::DataSet& ds);
std::vector<int32_t> read_i32(const H5::DataSet& ds);
// Rows [start, start+count) of a dataset whose first dimension is time.
ArrayU8 read_u8_rows(const H5::DataSet& ds, int64_t start, int64_t count);

template <class T>
H5::PredType mem_type();

// Writes `data` with `shape`; chunking by row (one frame per chunk) + gzip when level > 0.
void write_dataset(H5::Group& g, const std::string& name, const H5::PredType& file_type, const H5::PredType& mem,
                   const std::vector<int64_t>& shape, const void* data, int gzip_level, bool chunk_rows);

void write_string_attr(H5::H5Object& obj, const std::string& name, const std::string& value);
void write_int_attr(H5::H5Object& obj, const std::string& name, int64_t value);
void write_f64_array_attr(H5::H5Object& obj, const std::string& name, const std::vector<double>& v);
// Empty string when absent; reads fixed- and variable-length strings.
std::string read_string_attr(const H5::H5Object& obj, const std::string& name);
// `fallback` when absent.
int64_t read_int_attr(const H5::H5Object& obj, const std::string& name, int64_t fallback);
std::vector<double> read_f64_array_attr(const H5::H5Object& obj, const std::string& name);

}  // namespace lotus::data::h5
