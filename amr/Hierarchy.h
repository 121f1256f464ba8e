// Hierarchy<D>: levels 0..L of a block-structured AMR grid, and regridding. The hierarchy owns no
// field data: whoever does (a solver, a scene) implements HierarchyHooks, and regrid calls them in
// the documented order below.
//
// Regrid (Hierarchy::regrid(lbase, time)) in order:
//   1. For l = finest possible - 1 down to lbase: ask hooks.tag_cells(l) for this rank's tags on
//      level l (only where level l exists), add the cells that must stay refined so that level l+2
//      nests inside level l+1 (coarsened new level-(l+2) boxes grown by nesting_buffer), grow tags by
//      tag_buffer, cluster (Berger–Rigoutsos, blocking factor, efficiency, max box size) into the new
//      boxes of level l+1. Levels given by fixed refine boxes take those boxes instead.
//   2. Load balance each new level (cells + hooks.extra_work per box).
//   3. For l = lbase+1 up to the new finest level, coarse to fine:
//        - a level that did not exist:       hooks.make_level_from_coarse(l, new_level, time)
//        - a level whose boxes/owners changed: hooks.remake_level(l, new_level, time); while it
//          runs, level(l) is still the old level and levels < l are already the new ones
//        - an unchanged level:               no call
//      and then level l becomes the new level.
//   4. For levels above the new finest, from the finest down: hooks.clear_level(l), then the level
//      is removed.
#pragma once

#include <functional>
#include <vector>

#include "amr/Level.h"

namespace valveflow::amr {

template <int D>
struct HierarchyParams {
  int max_levels = 1;       // 1: a uniform grid
  std::vector<int> ratios;  // ratios[l]: refinement ratio from level l to l+1 (2 or 4)
  int blocking_factor = 8;  // fine-level boxes are aligned to this many fine cells
  int max_box_size = 64;    // longest box side, in cells of the box's own level
  double efficiency = 0.7;  // minimum tagged fraction of a box (Berger–Rigoutsos)
  int nesting_buffer = 2;   // level l+1 keeps this many level-l cells inside level l
  int tag_buffer = 1;       // tags are grown by this many cells before clustering
  // Every level made from tags (and level 0) has at least as many boxes as there are ranks, where its
  // boxes can be halved along blocking-factor lines (split_to_count in Cluster.h): a level of fewer
  // boxes than ranks leaves ranks idle while its owners work on it.
  bool split_for_ranks = true;
  // fixed_boxes[l] (level-l index space, l >= 1): when non-empty, level l is exactly these boxes
  // (level-by-level refinement studies), or, when the hooks tag cells of level l−1 too, these boxes
  // and the tagged cells, clustered together. Checked by the constructor.
  std::vector<BoxList<D>> fixed_boxes;
};

template <int D>
class HierarchyHooks {
 public:
  virtual ~HierarchyHooks() = default;
  // Appends this rank's tagged cells of level l (cells of l to be covered by level l+1).
  virtual void tag_cells(int l, std::vector<IntVect<D>>& tags, double time) = 0;
  // Level l made for the first time at initialization: set initial data.
  virtual void make_level_from_scratch(int l, const Level<D>& level, double time) = 0;
  // Level l new during a regrid: fill from the (new) coarser level.
  virtual void make_level_from_coarse(int l, const Level<D>& level, double time) = 0;
  // Level l changed: copy from the old level where it overlaps, fill the rest from the coarser level.
  virtual void remake_level(int l, const Level<D>& level, double time) = 0;
  // Level l is going away.
  virtual void clear_level(int l) = 0;
  // Work of a box beyond its cell count (e.g. Lagrangian points on it), for load balance.
  virtual double extra_work(int /*l*/, const Box<D>& /*b*/) const { return 0.0; }
};

template <int D>
class Hierarchy {
 public:
  Hierarchy(const Geometry<D>& level0, const HierarchyParams<D>& params, Comm comm = Comm());

  int num_levels() const { return static_cast<int>(levels_.size()); }
  int finest_level() const { return num_levels() - 1; }
  int max_levels() const { return params_.max_levels; }
  const Level<D>& level(int l) const { return levels_[l]; }
  const Geometry<D>& geometry(int l) const { return geoms_[l]; }
  int ratio(int l) const { return l == 0 ? 1 : params_.ratios[l - 1]; }  // to level l-1
  const HierarchyParams<D>& params() const { return params_; }
  Comm comm() const { return comm_; }
  std::int64_t num_cells() const;  // all levels, covered cells included

  // Builds level 0 (the domain chopped to max_box_size) and the finer levels from tags, calling
  // make_level_from_scratch for each, then regrids until the levels are consistent.
  void init_from_scratch(HierarchyHooks<D>& hooks, double time);
  // Rebuilds levels lbase+1.. from tags; the order of hook calls is documented at the top.
  void regrid(HierarchyHooks<D>& hooks, int lbase, double time);
  // Installs level l with given boxes (restart, tests); owners are balanced for this communicator.
  // Returns the new level; does not call hooks.
  const Level<D>& set_level(int l, const BoxList<D>& boxes, const std::vector<double>& extra_work = {});
  // Level l on these boxes with these owners (one per box, each a rank of the communicator): a restart
  // on the rank count that wrote the checkpoint keeps the owners its run had. Error when they do not fit.
  const Level<D>& set_level_owned(int l, const BoxList<D>& boxes, const Owners& owners);
  // Removes levels above l (no hooks).
  void truncate(int finest);

  // Owners for a new level's boxes on this communicator.
  Owners balance_boxes(const BoxList<D>& boxes, const std::vector<double>& extra_work) const;

 private:
  BoxList<D> boxes_from_tags(HierarchyHooks<D>& hooks, int l, const BoxList<D>* finer_new, double time) const;
  BoxList<D> clip_to_nesting(const BoxList<D>& fine, int l, const BoxList<D>& coarse) const;
  // boxes split (split_to_count) so that each rank can own some of them, when split_for_ranks.
  BoxList<D> for_ranks(BoxList<D> boxes) const;
  void check_params() const;

  Geometry<D> geom0_;
  HierarchyParams<D> params_;
  Comm comm_;
  std::vector<Geometry<D>> geoms_;  // per possible level
  std::vector<Level<D>> levels_;
};

}  // namespace valveflow::amr
