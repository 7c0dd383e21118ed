#include "lotus/data/hdf5_memory.h"

#include <string>
#include <vector>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/data/hdf5_lock.h"

namespace lotus::data {

namespace {

H5::FileAccPropList core_fapl(size_t increment) {
  H5::FileAccPropList fapl;
  // No backing store: the file lives in memory only.
  if (H5Pset_fapl_core(fapl.getId(), increment, 0) < 0) throw Error("cannot set up an in-memory HDF5 file");
  return fapl;
}

}  // namespace

MemoryH5File::MemoryH5File(const std::string& name, size_t increment)
    : file_(name, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, core_fapl(increment)) {}

std::string MemoryH5File::image() {
  file_.flush(H5F_SCOPE_GLOBAL);
  const ssize_t n = H5Fget_file_image(file_.getId(), nullptr, 0);
  if (n < 0) throw Error("cannot take the in-memory file's image");
  std::string bytes(static_cast<size_t>(n), '\0');
  if (H5Fget_file_image(file_.getId(), bytes.data(), bytes.size()) != n)
    throw Error("cannot copy the in-memory file's image");
  return bytes;
}

void write_hdf5_atomic(const std::filesystem::path& path, const std::string& what,
                       const std::function<void(H5::H5File&)>& build) {
  std::string image;
  {
    auto hdf5 = hdf5_lock();
    H5::Exception::dontPrint();
    try {
      MemoryH5File f(path.filename().string());
      build(f.file());
      image = f.image();
    } catch (const H5::Exception& e) {
      throw Error(path.string() + ": cannot write " + what + ": " + e.getDetailMsg());
    } catch (const Error& e) {
      throw Error(path.string() + ": cannot write " + what + ": " + e.what());
    }
  }
  files::write_text_atomic(path, image);
}

}  // namespace lotus::data
