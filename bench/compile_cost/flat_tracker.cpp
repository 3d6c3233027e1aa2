// The flatness-based tracker of the unicycle along a cubic flat-output trajectory.
#include <ctrl/flatness/unicycle.hpp>

double probe(const ctrl::Vector<double, 4>& x) {
  const ctrl::UnicycleFlatness flat;
  const auto traj = ctrl::flat_trajectory_between(flat, ctrl::Vector<double, 4>(0, 0, 0.5, 0),
                                                  ctrl::Vector<double, 4>(5, 5, 0.5, 0), 10.0);
  auto tracker = ctrl::make_flat_tracker(flat, ctrl::flat_reference<2>(traj.value()));
  return tracker(1.0, x)(0);
}
