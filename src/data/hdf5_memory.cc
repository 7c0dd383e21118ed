#include "lotus/data/hdf5_memory.h"

#include <string>
#include <vector>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/data/hdf5_lock.h"

namespace lotus::data {

void write_hdf5_atomic(const std::filesystem::path& path, const std::string& what,
                       const std::function<void(H5::H5File&)>& build) {
  std::string image;
  {
    auto hdf5 = hdf5_lock();  // HDF5 is entered by one thread at a time
    H5::Exception::dontPrint();
    try {
      H5::FileAccPropList fapl;
      // 1 MB increments, no backing store: the file lives in memory only.
      if (H5Pset_fapl_core(fapl.getId(), size_t{1} << 20, 0) < 0) throw Error("cannot set up an in-memory HDF5 file");
      H5::H5File f(path.filename().string(), H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, fapl);
      build(f);
      f.flush(H5F_SCOPE_GLOBAL);
      const ssize_t n = H5Fget_file_image(f.getId(), nullptr, 0);
      if (n < 0) throw Error("cannot take the in-memory file's image");
      image.resize(static_cast<size_t>(n));
      if (H5Fget_file_image(f.getId(), image.data(), image.size()) != n) throw Error("cannot copy the in-memory file's image");
      f.close();
    } catch (const H5::Exception& e) {
      throw Error(path.string() + ": cannot write " + what + ": " + e.getDetailMsg());
    } catch (const Error& e) {
      throw Error(path.string() + ": cannot write " + what + ": " + e.what());
    }
  }
  files::write_text_atomic(path, image);
}

}  // namespace lotus::data
