#include "hdf5_util.h"

#include <algorithm>
#include <limits>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"
#include "lotus/data/hdf5_probe.h"

namespace lotus::data::h5 {

void quiet() { H5::Exception::dontPrint(); }

}  // namespace lotus::data::h5

namespace lotus::data {
std::recursive_mutex& hdf5_mutex() {
  static std::recursive_mutex m;
  return m;
}
}  // namespace lotus::data

namespace lotus::data::h5 {

std::vector<int64_t> shape_of(const H5::DataSet& ds) {
  H5::DataSpace sp = ds.getSpace();
  int rank = sp.getSimpleExtentNdims();
  std::vector<hsize_t> dims(static_cast<size_t>(std::max(rank, 0)));
  if (rank > 0) sp.getSimpleExtentDims(dims.data());
  return std::vector<int64_t>(dims.begin(), dims.end());
}

std::string dtype_name(const H5::DataSet& ds) {
  H5T_class_t cls = ds.getTypeClass();
  size_t size = ds.getDataType().getSize();
  if (cls == H5T_FLOAT) return "float" + std::to_string(size * 8);
  if (cls == H5T_INTEGER) {
    H5::IntType it = ds.getIntType();
    return std::string(it.getSign() == H5T_SGN_NONE ? "uint" : "int") + std::to_string(size * 8);
  }
  if (cls == H5T_STRING) return "string";
  return "other";
}

bool is_float(const H5::DataSet& ds) { return ds.getTypeClass() == H5T_FLOAT; }
bool is_integer(const H5::DataSet& ds) { return ds.getTypeClass() == H5T_INTEGER; }
bool is_uint8(const H5::DataSet& ds) { return dtype_name(ds) == "uint8"; }

template <>
H5::PredType mem_type<double>() {
  return H5::PredType::NATIVE_DOUBLE;
}
template <>
H5::PredType mem_type<float>() {
  return H5::PredType::NATIVE_FLOAT;
}
template <>
H5::PredType mem_type<uint8_t>() {
  return H5::PredType::NATIVE_UINT8;
}
template <>
H5::PredType mem_type<int32_t>() {
  return H5::PredType::NATIVE_INT32;
}

}  // namespace lotus::data::h5

namespace lotus::data {

void check_read_size(const H5::DataSet& ds, const std::vector<int64_t>& shape, size_t mem_elem_size) {
  // Elements, with overflow checked: a crafted dataspace can declare 2^40 x 7.
  uint64_t n = 1;
  for (int64_t d : shape) {
    if (d < 0) throw Error("negative dimension in the declared shape");
    if (d != 0 && n > std::numeric_limits<uint64_t>::max() / static_cast<uint64_t>(d))
      throw Error("declared shape overflows");
    n *= static_cast<uint64_t>(d);
  }
  if (n == 0) return;
  const uint64_t file_elem = ds.getDataType().getSize();
  const uint64_t stored = H5Dget_storage_size(ds.getId());
  // The chunk index itself may lie: a chunk "stored" in 1.6 GB of a 57 KB file made libhdf5 allocate
  // 1.6 GB for it (found by fuzz/fuzz_dataset). No dataset stores more than its file holds.
  hsize_t file_size = 0;
  bool have_size = false;
  if (const hid_t f = H5Iget_file_id(ds.getId()); f >= 0) {
    have_size = H5Fget_filesize(f, &file_size) >= 0;
    H5Fclose(f);
  }
  if (have_size && stored > file_size)
    throw Error(strings::format("the file says it stores %llu bytes for it, more than the file's %llu (corrupted?)",
                                static_cast<unsigned long long>(stored), static_cast<unsigned long long>(file_size)));
  const auto mb = [](double b) { return strings::format("%.1f MB", b / 1e6); };
  if (n > kMaxReadBytes / std::max<uint64_t>(mem_elem_size, 1))
    throw Error(strings::format("declares %llu elements (%s in memory), more than the %s one read may take",
                                static_cast<unsigned long long>(n), mb(double(n) * double(mem_elem_size)).c_str(),
                                mb(double(kMaxReadBytes)).c_str()));
  if (file_elem > 0 && n > (stored * kMaxCompression + (uint64_t{1} << 16)) / file_elem)
    throw Error(strings::format("declares %s of data but the file stores %llu bytes for it (truncated or corrupted?)",
                                mb(double(n) * double(file_elem)).c_str(), static_cast<unsigned long long>(stored)));
}

}  // namespace lotus::data

namespace lotus::data::h5 {

namespace {
template <class T>
Array<T> read_all(const H5::DataSet& ds) {
  const auto shape = shape_of(ds);
  check_read_size(ds, shape, sizeof(T));
  Array<T> a(shape);
  if (!a.data.empty()) ds.read(a.data.data(), mem_type<T>());
  return a;
}
}  // namespace

ArrayF64 read_f64(const H5::DataSet& ds) { return read_all<double>(ds); }
ArrayF32 read_f32(const H5::DataSet& ds) { return read_all<float>(ds); }
ArrayU8 read_u8(const H5::DataSet& ds) { return read_all<uint8_t>(ds); }
std::vector<int32_t> read_i32(const H5::DataSet& ds) { return read_all<int32_t>(ds).data; }

ArrayU8 read_u8_rows(const H5::DataSet& ds, int64_t start, int64_t count) {
  std::vector<int64_t> shape = shape_of(ds);
  if (shape.empty() || start < 0 || count < 0 || start + count > shape[0])
    throw Error("frames [" + std::to_string(start) + ", " + std::to_string(start + count) + ") out of range (length " +
                std::to_string(shape.empty() ? 0 : shape[0]) + ")");
  shape[0] = count;
  check_read_size(ds, shape, 1);
  ArrayU8 a(shape);
  if (count == 0) return a;
  H5::DataSpace file_space = ds.getSpace();
  std::vector<hsize_t> off(shape.size(), 0), cnt(shape.begin(), shape.end());
  off[0] = static_cast<hsize_t>(start);
  file_space.selectHyperslab(H5S_SELECT_SET, cnt.data(), off.data());
  H5::DataSpace mem_space(static_cast<int>(cnt.size()), cnt.data());
  ds.read(a.data.data(), H5::PredType::NATIVE_UINT8, mem_space, file_space);
  return a;
}

void write_dataset(H5::Group& g, const std::string& name, const H5::PredType& file_type, const H5::PredType& mem,
                   const std::vector<int64_t>& shape, const void* data, int gzip_level, bool chunk_rows) {
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList plist;
  if (chunk_rows && !dims.empty() && dims[0] > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;
    plist.setChunk(static_cast<int>(chunk.size()), chunk.data());
    if (gzip_level > 0) plist.setDeflate(gzip_level);
  }
  H5::DataSet ds = g.createDataSet(name, file_type, space, plist);
  bool empty = std::any_of(dims.begin(), dims.end(), [](hsize_t d) { return d == 0; });
  if (!empty) ds.write(data, mem);
}

void write_string_attr(H5::H5Object& obj, const std::string& name, const std::string& value) {
  H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
  t.setCset(H5T_CSET_UTF8);
  H5::Attribute a = obj.createAttribute(name, t, H5::DataSpace(H5S_SCALAR));
  a.write(t, value);
}

void write_int_attr(H5::H5Object& obj, const std::string& name, int64_t value) {
  H5::Attribute a = obj.createAttribute(name, H5::PredType::STD_I64LE, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_INT64, &value);
}

void write_f64_array_attr(H5::H5Object& obj, const std::string& name, const std::vector<double>& v) {
  hsize_t n = v.size();
  H5::DataSpace sp(1, &n);
  H5::Attribute a = obj.createAttribute(name, H5::PredType::IEEE_F64LE, sp);
  if (n) a.write(H5::PredType::NATIVE_DOUBLE, v.data());
}

std::string read_string_attr(const H5::H5Object& obj, const std::string& name) {
  return read_string_attribute(obj, name);
}

int64_t read_int_attr(const H5::H5Object& obj, const std::string& name, int64_t fallback) {
  if (!obj.attrExists(name)) return fallback;
  H5::Attribute a = obj.openAttribute(name);
  if (a.getTypeClass() != H5T_INTEGER && a.getTypeClass() != H5T_FLOAT) return fallback;
  if (a.getSpace().getSimpleExtentNpoints() != 1) return fallback;
  int64_t v = fallback;
  a.read(H5::PredType::NATIVE_INT64, &v);
  return v;
}

std::vector<double> read_f64_array_attr(const H5::H5Object& obj, const std::string& name) {
  if (!obj.attrExists(name)) return {};
  H5::Attribute a = obj.openAttribute(name);
  if (a.getTypeClass() != H5T_FLOAT && a.getTypeClass() != H5T_INTEGER) return {};
  std::vector<double> v(static_cast<size_t>(a.getSpace().getSimpleExtentNpoints()));
  if (!v.empty()) a.read(H5::PredType::NATIVE_DOUBLE, v.data());
  return v;
}

}  // namespace lotus::data::h5
