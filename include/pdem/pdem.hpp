#pragma once
/// pdem: coupled bond-based peridynamics and DEM for fracture of
/// cohesive-frictional geomaterials. The only include a user needs.

#include <pdem/version.hpp>
#include <pdem/errors.hpp>
#include <pdem/types.hpp>
#include <pdem/concepts.hpp>

#include <pdem/geometry/shapes.hpp>
#include <pdem/geometry/polygon.hpp>
#include <pdem/geometry/lattice_anchored.hpp>
#include <pdem/scene/material.hpp>
#include <pdem/scene/scene.hpp>

#include <pdem/search/cell_grid.hpp>
#include <pdem/search/families.hpp>
#include <pdem/search/cell_list.hpp>
#include <pdem/search/kdtree.hpp>

#include <pdem/bond/kinematics.hpp>
#include <pdem/bond/micromodulus.hpp>
#include <pdem/bond/pmb.hpp>
#include <pdem/bond/bilinear_softening.hpp>

#include <pdem/integrate/node_state.hpp>
#include <pdem/integrate/rotation.hpp>
#include <pdem/integrate/velocity_verlet.hpp>
#include <pdem/integrate/adaptive_dynamic_relaxation.hpp>
#include <pdem/integrate/local_damping.hpp>

#include <pdem/contact/config.hpp>
#include <pdem/contact/contact_terms.hpp>
#include <pdem/contact/no_contact.hpp>
#include <pdem/contact/wall.hpp>
#include <pdem/contact/hertz_mindlin.hpp>
#include <pdem/contact/contact_engine.hpp>

#include <pdem/stable_step.hpp>
#include <pdem/solver/config.hpp>
#include <pdem/solver.hpp>
#include <pdem/observe/observables.hpp>

#include <pdem/io/csv.hpp>
#include <pdem/io/pvd.hpp>
#include <pdem/io/vtu.hpp>
#include <pdem/io/plot.hpp>
#include <pdem/io/section.hpp>
#include <pdem/io/recorder.hpp>
#include <pdem/io/checkpoint.hpp>
#include <pdem/io/checkpoint_schedule.hpp>
#include <pdem/io/run_checkpoint.hpp>
#include <pdem/parallel/communicator.hpp>
#include <pdem/parallel/exact_sum.hpp>
#include <pdem/parallel/halo.hpp>
#include <pdem/parallel/rcb.hpp>
#include <pdem/parallel/balancer.hpp>
