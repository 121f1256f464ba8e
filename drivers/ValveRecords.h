// The records of a valve (keys valve.*, docs/valves.md): the flow rate through a cross-section of the
// vessel just downstream of the valve, the pressures at a point upstream and one downstream of it (or
// their means over the vessel's cross-sections there, valve.pressure_radius), and
// what a cardiovascular modeler reads off them over a beat — forward and regurgitant volume, the peak
// flow rate, the pressure difference the closed valve holds and its leak, the peak upstream pressure
// and its time, and the least and largest stretch of each fiber family of the structures.
//
// Columns of timeseries.csv: valve_flow_rate (Q, cm^3/s; 2D: cm^2/s), valve_volume (∫Q dt),
// valve_p_upstream, valve_p_downstream (dyn/cm^2, p^{n+½}). summary.json: valve.forward_volume
// (∫ max(Q, 0) dt), valve.regurgitant_volume (∫ max(−Q, 0) dt), valve.peak_flow_rate,
// valve.closed_pressure_difference (the mean of p_downstream − p_upstream over the time the valve is
// closed: while that difference exceeds valve.closed_pressure), valve.closed_leak_rate (the mean −Q
// over the same time), valve.closed_time, valve.peak_upstream_pressure with
// valve.peak_upstream_pressure_time, and per fiber family valve.stretch.FAMILY.min / .max over the
// run. The integrals are over the time series' rows (rectangle rule at each row). The accumulators are
// a checkpoint participant ("valve"): a run restarted mid-beat reports the whole beat.
#pragma once

#include <vector>

#include "drivers/FluidScene.h"
#include "drivers/Run.h"
#include "drivers/Scene.h"
#include "drivers/SceneKeys.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::driver {

std::vector<KeyDecl> valve_keys();
// valve.flow_plane given (one region).
bool has_valve(const Scene& scene);
// InputError naming the key: not exactly one region in valve.flow_plane, a point that is not dim
// numbers inside the domain, valve.* keys without valve.flow_plane.
void validate_valve(const Scene& scene);

// `base` (the scene's other extras, whose NAME_FAMILY_stretch_min/max columns it reads) followed by
// the valve's columns; registers the accumulators as a checkpoint participant of ins.
template <int D>
FluidExtras valve_records(const Scene& scene, RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins,
                          FluidExtras base);

}  // namespace valveflow::driver
