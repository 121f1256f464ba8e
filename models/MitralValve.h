// The paper's chorded prosthetic mitral valve (§4.1) as a structure builder, `mitral_leaflets`
// (docs/valves.md, "The 3D mitral valve"); its pipe is the `pipe` builder (models/AorticValve.h).
//
// In the vessel's frame (axis w downstream, the annulus at w = 0 centred at structure.center), with a
// the direction of the anterior leaflet's middle (structure.rotation) and l across: the commissures
// are on the annulus at ±α_c from a (commissure_angle, 60°: the anterior leaflet spans a third of the
// annulus, the posterior two thirds). Closed, the leaflets meet along the coaptation curve at
// w = L_c (coaptation_length): across the pipe at s = l·X from −s_c to s_c, s_c = R sin α_c,
// t = a·X = −δ_c + (R cos α_c + δ_c)(s/s_c)², through the point δ_c (coaptation_offset) towards the
// posterior wall and up to the commissures on the wall. Each leaflet is lofted from its attachment
// arc on the annulus to that curve, moved gap/2 to its own side (tapering to 0 at the commissures),
// with two fiber families of the membrane stiffness E t; its ends are commissural posts (anchored
// columns along the wall from the annulus to w = L_c), its attachment row anchored. Chordae: each
// runs up a column of its leaflet from the annulus to the free edge (cables beside the membrane's
// radial fibers: "they attach to the leaflets and continue through the leaflet surfaces") and on,
// a free cable of nodes, to one of two papillary points (CAPs) at w = L_p, s = ±p_s, t = 0; the
// chords of the free edge's half s > 0 to the CAP at +p_s. Chord links are cables (law 2) of
// stiffness E A/ℓ (the free part's rest lengths chord_slack × as built); the CAPs are target points
// (cap_stiffness) that structure.target_motion moves.
#pragma once

#include "models/StructureBuilders.h"

namespace valveflow::models {

StructureBuilderInfo mitral_leaflets_info();

}  // namespace valveflow::models
