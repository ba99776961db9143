#pragma once
/// The two scenes of the source paper (docs/model.md 5): the diametral
/// compression (DC, Brazilian) disc with its 15 mm pre-crack, and the stack
/// of three crushable discs. Geometry only (no solver, no walls): the
/// drivers and the scene tests share these builders.
///
/// Frame: the disc axis is y, the load is along z, the disc face is the
/// x-z plane. The DC disc is centred at the origin (its mid-plane is y = 0);
/// the stack's discs are centred at x = y = 0, z = 25, 75, 125 mm.

#include <pdem/pdem.hpp>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace pdem::examples {

/// Geometry of the paper's disc specimen (docs/model.md 5.1).
struct DiscGeometry {
  double diameter = 0.050;   ///< D [m]
  double thickness = 0.025;  ///< t [m]
  int resolution = 32;       ///< nodes across the diameter; h = D / resolution

  /// Lattice spacing h [m].
  double h() const { return diameter / double(resolution); }
  /// Analytic volume pi D^2 t / 4 [m^3].
  double volume() const { return std::numbers::pi * 0.25 * diameter * diameter * thickness; }

  /// Throws pdem::InvalidArgument when the resolution cannot hold the disc.
  void validate() const {
    detail::require(resolution >= 4, "resolution", resolution, "needs at least 4 nodes across the diameter");
    detail::require_positive("diameter", diameter);
    detail::require_positive("thickness", thickness);
  }

  /// The disc centred at `centre`, axis along y, on a lattice that puts
  /// exactly round(D/h) layers across the diameter and round(t/h) across the
  /// thickness (pdem::lattice_centred).
  LatticeAnchored<Cylinder> shape(const Vec3d& centre) const {
    return lattice_centred(Cylinder(centre, Vec3d::UnitY(), 0.5 * diameter, thickness), h());
  }
};

/// The paper's pre-crack (docs/model.md 5.1, 2.4): a segment of `length` through
/// `centre` at `angle_deg` to the horizontal x axis in the x-z plane,
/// extended along y through the whole thickness (and one spacing beyond, so
/// the bonds of the face nodes are cut too).
struct PrecrackGeometry {
  double length = 0.015;  ///< crack length in the disc face [m]
  double angle_deg = 45;  ///< angle to the horizontal [deg]

  /// Unit vector along the crack in the x-z plane.
  Vec3d direction() const {
    const double a = angle_deg * std::numbers::pi / 180.0;
    return {std::cos(a), 0.0, std::sin(a)};
  }
  /// The two crack tips [m].
  Vec3d tip(const Vec3d& centre, int which) const {
    return centre + (which == 0 ? -0.5 : 0.5) * length * direction();
  }
  /// The crack polygon for a disc of thickness t and spacing h.
  Polygon polygon(const Vec3d& centre, double thickness, double h) const {
    return Polygon::rectangle(centre, 0.5 * length * direction(), Vec3d(0.0, 0.5 * thickness + h, 0.0));
  }
};

/// The DC scene: one pre-cracked disc.
struct DcScene {
  Scene scene;
  DiscGeometry disc;
  PrecrackGeometry crack;
  Vec3d centre = Vec3d::Zero();  ///< disc centre [m]
  double z_bottom = 0.0;         ///< lowest node centre [m]
  double z_top = 0.0;            ///< highest node centre [m]
  /// Lower wall plane: tangent to the lowest node spheres (radius h/2) [m].
  double lower_wall_z() const { return z_bottom - 0.5 * scene.h(); }
  /// Upper wall plane: tangent to the highest node spheres [m].
  double upper_wall_z() const { return z_top + 0.5 * scene.h(); }
};

/// Builds the DC scene of docs/model.md 5.1 with `material` for the disc.
inline DcScene make_dc_scene(const DiscGeometry& disc, const Material& material,
                             const PrecrackGeometry& crack = {}, bool with_precrack = true) {
  disc.validate();
  DcScene s{.scene = Scene(disc.h()), .disc = disc, .crack = crack, .centre = Vec3d::Zero(), .z_bottom = 0.0, .z_top = 0.0};
  s.scene.add_body(disc.shape(s.centre), material, "disc");
  if (with_precrack) s.scene.add_precrack(crack.polygon(s.centre, disc.thickness, disc.h()));
  const Body& b = s.scene.bodies().front();
  s.z_bottom = b.bounds.lo.z();
  s.z_top = b.bounds.hi.z();
  return s;
}

/// The stack scene of docs/model.md 5.2: three uncracked discs.
struct StackScene {
  Scene scene;
  DiscGeometry disc;
  std::vector<Vec3d> centres;             ///< disc centres, lower to upper [m]
  std::vector<std::string> names{"lower", "middle", "upper"};
  double z_bottom = 0.0;                  ///< lowest node centre [m]
  double z_top = 0.0;                     ///< highest node centre [m]
  /// Bottom wall plane (tangent to the lowest node spheres; 0 in the paper) [m].
  double lower_wall_z() const { return z_bottom - 0.5 * scene.h(); }
  /// Top wall plane at the start (tangent; 150 mm in the paper) [m].
  double upper_wall_z() const { return z_top + 0.5 * scene.h(); }
};

/// Builds the three-disc stack: discs of `disc` geometry centred at
/// z = D/2, 3D/2, 5D/2 (25, 75, 125 mm), touching each other.
inline StackScene make_stack_scene(const DiscGeometry& disc, const Material& material) {
  disc.validate();
  StackScene s{.scene = Scene(disc.h()), .disc = disc, .centres = {}, .names = {"lower", "middle", "upper"}, .z_bottom = 0.0, .z_top = 0.0};
  for (int k = 0; k < 3; ++k) {
    const Vec3d c(0.0, 0.0, (0.5 + k) * disc.diameter);
    s.centres.push_back(c);
    s.scene.add_body(disc.shape(c), material, s.names[std::size_t(k)]);
  }
  s.z_bottom = s.scene.bodies().front().bounds.lo.z();
  s.z_top = s.scene.bodies().back().bounds.hi.z();
  return s;
}

}  // namespace pdem::examples
