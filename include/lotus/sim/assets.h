// The MJCF scene files (assets/tabletop/*.xml). They are embedded into the binary at build time, so
// nothing needs to be found at run time; setting LOTUS_ASSETS=<folder> makes the loader read
// <folder>/<name> instead (for editing a scene without rebuilding).
#pragma once

#include <string>
#include <vector>

#include "lotus/sim/physics.h"

namespace lotus::sim {

// Names of the embedded files, e.g. "tabletop/goal_scene.xml".
std::vector<std::string> asset_names();

// The text of one file: from LOTUS_ASSETS when set, else the embedded copy. A lotus::Error names
// the file (and the closest embedded name) when it does not exist.
std::string asset_text(const std::string& name);

// The scene with every <include file="..."/> replaced by the included <mujocoinclude> body
// (files resolved relative to the including file): one self-contained MJCF document, the
// `model_file` attribute of our datasets.
std::string expanded_scene_xml(const std::string& name);

// The compiled model of a scene. The first call compiles and caches it; every call returns a fresh
// copy the caller owns. Thread-safe. Errors name the scene and MuJoCo's message.
ModelPtr load_scene(const std::string& name);

// Compiles MJCF text (for tests and hand-written scenes); `label` names it in errors.
ModelPtr compile_xml(const std::string& xml, const std::string& label);

}  // namespace lotus::sim
