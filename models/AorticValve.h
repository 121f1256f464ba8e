// The paper's natural aortic valve (§4.2) as two structure builders (docs/valves.md, "The 3D aortic
// valve"): the aortic root, a semi-rigid wall with three sinuses, and its three leaflets.
//
// The root's shape is a Reul-type three-arc root. Along the vessel axis z (z = 0 the plane of the
// leaflets' lowest points, the basal ring), the commissural radius r_c(z) blends from r_b (z ≤ 0) to
// r_stj (z ≥ H_s, the sinotubular junction) by a half cosine; a sinus of depth
// δ(z) = δ_max sin(π (z/H_s)^γ) on 0 < z < H_s, γ = ln ½ / ln ζ, bulges out between each pair of
// commissures (at the angles θ₀ + 0°, 120°, 240°), widest at z = ζ H_s. A cross-section is three
// circular arcs, each through two commissure points at radius r_c and the sinus apex at r_c + δ on
// their bisector: half-chord a = (√3/2) r_c, sagitta s = r_c + δ − r_c/2, arc radius
// ρ = (a² + s²)/(2s), centre on the bisector at e = r_c + δ − ρ from the axis, so that the wall is at
// r(θ, z) = e cos ψ + √(ρ² − e² sin² ψ), ψ the angle from the bisector (δ = 0: the circle r_c).
#pragma once

#include <array>

#include "models/StructureBuilders.h"

namespace valveflow::models {

struct AorticRootShape {
  double rb = 1.25;       // basal (annulus) radius r_b
  double Hs = 1.78;       // sinus height H_s: basal ring to sinotubular junction (= commissure height)
  double r_stj = 1.25;    // sinotubular junction radius
  double depth = 0.55;    // δ_max, the sinuses' greatest depth
  double widest = 0.4;    // ζ: the sinuses are widest at z = ζ H_s
  double rotation = 0.0;  // θ₀, the first commissure's angle (radians)

  double commissure_radius(double z) const;
  double sinus_depth(double z) const;
  // The wall's radius at angle θ (radians) and height z.
  double radius(double theta, double z) const;
};

// The builders (registered in models/StructureBuilders.cpp).
StructureBuilderInfo aortic_root_info();
StructureBuilderInfo aortic_leaflets_info();
// A straight pipe (the mitral valve's chamber): the root's wall without sinuses.
StructureBuilderInfo pipe_info();

}  // namespace valveflow::models
