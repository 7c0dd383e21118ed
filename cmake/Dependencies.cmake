# Every third-party lookup in one place. All packages come from Debian (scripts/bootstrap).

find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(Torch REQUIRED)
find_package(PNG REQUIRED)
find_package(GIF REQUIRED)

# Spectra is header-only; Debian ships no CMake config for 1.0.1.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsSolver.h REQUIRED)
add_library(lotus_spectra INTERFACE)
target_include_directories(lotus_spectra SYSTEM INTERFACE "${SPECTRA_INCLUDE_DIR}")
target_link_libraries(lotus_spectra INTERFACE Eigen3::Eigen)

# MuJoCo: Debian's config lists /usr/include/libqhull_r, which exists only with libqhull-dev.
# Filter it out so a missing qhull does not break configuration.
find_package(mujoco REQUIRED)
get_target_property(_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
if(_mj_inc)
  list(FILTER _mj_inc EXCLUDE REGEX "libqhull_r")
  set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mj_inc}")
endif()

# Offscreen GL: OSMesa (default) and EGL surfaceless (fallback). MuJoCo's glad loader finds the
# entry points among the libraries already loaded, so we link the platform library only.
find_library(OSMESA_LIBRARY OSMesa)
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h)
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL COMPONENTS EGL)

# lotus serve (src/serve): websocketpp over standalone asio, and msgpack-cxx; all three header-only.
# Debian's msgpack-cxx 4 installs its config as `msgpack` with the target msgpackc-cxx; we use it
# without Boost (MSGPACK_NO_BOOST).
find_package(websocketpp REQUIRED)
find_path(ASIO_INCLUDE_DIR asio.hpp REQUIRED)
find_package(msgpack 4 CONFIG REQUIRED)
add_library(lotus_websocketpp INTERFACE)
target_include_directories(lotus_websocketpp SYSTEM INTERFACE "${ASIO_INCLUDE_DIR}")
target_compile_definitions(lotus_websocketpp INTERFACE ASIO_STANDALONE)
target_link_libraries(lotus_websocketpp INTERFACE websocketpp::websocketpp Threads::Threads)
add_library(lotus_msgpack INTERFACE)
target_compile_definitions(lotus_msgpack INTERFACE MSGPACK_NO_BOOST)
target_link_libraries(lotus_msgpack INTERFACE msgpackc-cxx)

find_package(GTest)
find_package(benchmark)

# Torch's targets carry -D_GLIBCXX_USE_CXX11_ABI; keep our code consistent with them.
set(CMAKE_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${TORCH_CXX_FLAGS}")
