#include "orchestrator/capsule_shape.hpp"

#include "geometry/icosphere.hpp"
#include "geometry/surface.hpp"

namespace capsim::orch {

namespace {
geo::Mesh unit_sphere_mesh(const Scene& s) {
  const geo::BaseSolid base = s.mesh.base == "octahedron" ? geo::BaseSolid::kOctahedron : geo::BaseSolid::kIcosahedron;
  return geo::make_sphere(base, s.mesh.subdivisions, s.mesh.element == "p2" ? 2 : 1);
}
/// Unit-sphere nodes mapped to capsule.shape (ℓ = 1), node for node.
void map_to_shape(geo::Points& X, const Scene& s) {
  if (s.capsule.shape == "rbc") geo::map_to_evans_fung(X, s.capsule.orientation_deg);
  else geo::map_to_spheroid(X, s.capsule.shape == "spheroid" ? s.capsule.aspect_ratio : 1.0, s.capsule.orientation_deg);
}
}  // namespace

geo::Mesh build_reference_mesh(const Scene& s) {
  geo::Mesh m = unit_sphere_mesh(s);
  if (s.capsule.reference == "initial") map_to_shape(m.X, s);
  else geo::map_to_spheroid(m.X, s.capsule.reference == "spheroid" ? s.capsule.reference_aspect_ratio : 1.0, s.capsule.orientation_deg);
  return m;
}

geo::Mesh build_initial_mesh(const Scene& s) {
  geo::Mesh m = unit_sphere_mesh(s);
  map_to_shape(m.X, s);
  if (s.capsule.prestress != 0) m.X *= 1 + s.capsule.prestress;
  return m;
}

}  // namespace capsim::orch
