// The immersed structure of a `fluid` scene (keys structure.*, ib/): a membrane built from a few
// numbers (structure.kind = "ellipse" in 2D, "ellipsoid" in 3D) or IBAMR's structure files (structure.kind =
// "ibamr_files", structure.files = BASE for BASE.vertex, .spring, .target, .anchor), coupled to the
// flow by ib::IBMethod with the kernel structure.kernel. The finest level follows it (regridded when
// a node has moved half of structure.buffer finest cells), its positions are in the checkpoints, and
// the time series gets NAME_centroid_x, _y (_z), NAME_energy and, for the ellipse, NAME_area; with
// output.viz_interval, viz/NAME_<step>.xmf (nodes, springs as segments, nodal force) beside each fluid
// picture and viz/NAME.xmf, their time series.
#pragma once

#include <filesystem>
#include <vector>

#include "drivers/FluidScene.h"
#include "drivers/Scene.h"
#include "drivers/SceneKeys.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::driver {

std::vector<KeyDecl> structure_keys();
// InputError naming the key: a structure of unknown kind, an ellipse in 3D, files that do not read,
// nodes outside a walled side, a kernel without a boundary modification next to a wall. Returns the
// estimated cells of the finer levels that the structures' tags make (levels 1 to amr.levels − 1,
// from the structures as built; 0 without a structure or with one level), for the memory check.
double validate_structure(const Scene& scene);
bool has_structure(const Scene& scene);

// Attaches the structure to ins (before its levels are made) and returns what it adds to the loop.
// Builds every structure of the scene as a run would and writes it as DIR/NAME.h5 (valveflow's format,
// node sets included) and DIR/NAME.vertex, .spring, … (IBAMR's, families in comments); returns the
// files written. InputError when the scene has no structure or one does not fit IBAMR's format.
std::vector<std::filesystem::path> write_scene_structures(const Scene& scene,
                                                          const std::filesystem::path& dir);

template <int D>
FluidExtras attach_structure(const Scene& scene, RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins,
                             double finest_dx);

}  // namespace valveflow::driver
