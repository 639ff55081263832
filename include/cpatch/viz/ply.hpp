#pragma once
/// \file
/// A 3D scene for MeshLab / CloudCompare: coloured vertices (the cloud's
/// points) and coloured triangles (patch meshes by status, a grasp-frame
/// gizmo, detected circles as thin tubes), all in the sensor frame [m],
/// written as binary little-endian PLY (cpatch::viz).
///
/// \code
///   viz::PlyScene scene;
///   viz::append_cloud(scene, cloud);                           // valid points only
///   viz::append_patch(scene, fit.patch, PatchStatus::kSelected);
///   viz::append_frame_gizmo(scene, grasp.T_sensor_hand, 0.05);
///   std::string why;
///   if (!viz::write_ply(scene, "scene.ply", &why)) ...         // never prints
/// \endcode
///
/// File layout: `element vertex` with float x, y, z and uchar red, green,
/// blue (15 bytes each), then `element face` with `list uchar int
/// vertex_indices` (13 bytes per triangle). Cloud points are vertices that
/// no face uses, which both viewers show as points.

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cpatch/cloud/organized_cloud.hpp"
#include "cpatch/cloud/organized_view.hpp"
#include "cpatch/core/patch.hpp"
#include "cpatch/core/patch_sampling.hpp"
#include "cpatch/core/rigid_transform.hpp"
#include "cpatch/detect/shapes.hpp"
#include "cpatch/viz/image.hpp"
#include "cpatch/refine/patch_status.hpp"
#include "cpatch/viz/status_colours.hpp"

namespace cpatch::viz {

struct PlyScene {
  std::vector<Vec3f> vertices;               ///< sensor frame [m]
  std::vector<Rgb8> colours;                 ///< one per vertex
  std::vector<std::array<int, 3>> triangles;  ///< vertex indices

  /// False (reason in `why`) when the arrays disagree, a vertex is not
  /// finite or a triangle indexes outside the vertices.
  bool validate(std::string* why = nullptr) const {
    const auto fail = [why](const std::string& m) {
      if (why) *why = "PlyScene: " + m;
      return false;
    };
    if (colours.size() != vertices.size())
      return fail(std::to_string(colours.size()) + " colours for " + std::to_string(vertices.size()) + " vertices");
    for (std::size_t i = 0; i < vertices.size(); ++i)
      if (!vertices[i].allFinite()) return fail("vertex " + std::to_string(i) + " is not finite");
    const long long n = static_cast<long long>(vertices.size());
    for (std::size_t t = 0; t < triangles.size(); ++t)
      for (const int k : triangles[t])
        if (k < 0 || k >= n) return fail("triangle " + std::to_string(t) + " uses vertex " + std::to_string(k) +
                                         ", allowed [0, " + std::to_string(n) + ")");
    return true;
  }
};

/// Writes `scene` to `path` as binary little-endian PLY; false (reason in
/// `error`) when the scene is invalid or the file cannot be written (a
/// partly written file is removed).
bool write_ply(const PlyScene& scene, const std::string& path, std::string* error = nullptr);

/// The cloud's valid points as vertices, coloured by its per-point RGB or,
/// without one, `fallback`.
inline void append_cloud(PlyScene& scene, const OrganizedCloud& cloud, Rgb8 fallback = {170, 170, 170}) {
  const bool coloured = cloud.has_colors() && cloud.colors.size() == cloud.points.size();
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    scene.vertices.push_back(cloud.points[i]);
    scene.colours.push_back(coloured ? Rgb8{cloud.colors[i][0], cloud.colors[i][1], cloud.colors[i][2]} : fallback);
  }
}

/// The view's valid points as vertices coloured by the same pixel of
/// `colours` (e.g. a depth_image() of the view); false, appending nothing,
/// when the sizes differ.
inline bool append_cloud(PlyScene& scene, const OrganizedView& view, const Image& colours) {
  if (colours.width() != view.width() || colours.height() != view.height()) return false;
  for (std::size_t i = 0; i < view.size(); ++i) {
    if (!view.is_valid(i)) continue;
    scene.vertices.push_back(view.point(i));
    const Pixel p = view.pixel(i);
    scene.colours.push_back(colours.at(p.u, p.v));
  }
  return true;
}

/// A triangle mesh in one colour, every vertex moved `offset_m` along its
/// normal (a few millimetres lift a patch off the points it was fitted to,
/// so viewers do not z-fight).
template <typename S>
void append_mesh(PlyScene& scene, const PatchMesh<S>& mesh, Rgb8 colour, double offset_m = 0.0) {
  const int base = static_cast<int>(scene.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3d n = i < mesh.normals.size() ? mesh.normals[i].template cast<double>() : Vec3d::Zero();
    scene.vertices.push_back((mesh.vertices[i].template cast<double>() + offset_m * n).template cast<float>());
    scene.colours.push_back(colour);
  }
  for (const auto& t : mesh.triangles) scene.triangles.push_back({base + t[0], base + t[1], base + t[2]});
}

/// The patch's mesh (triangulate(patch, rings, segments)) in its status colour, lifted `offset_m` toward its +z side.
template <typename S>
void append_patch(PlyScene& scene, const Patch<S>& patch, PatchStatus status, double offset_m = 0.002,
                  int rings = 6, int segments = 32) {
  append_mesh(scene, triangulate(patch, rings, segments), status_colour(status), offset_m);
}

namespace detail {
/// A closed tube of `sides` facets along the closed polyline `centre_line` (unit normals `normals` per point).
inline void append_ring_tube(PlyScene& scene, const std::vector<Vec3d>& centre_line, const Vec3d& axis,
                             double radius_m, Rgb8 colour, int sides = 6) {
  const int n = static_cast<int>(centre_line.size()), base = static_cast<int>(scene.vertices.size());
  const Vec3d centre = [&] {
    Vec3d c = Vec3d::Zero();
    for (const Vec3d& p : centre_line) c += p;
    return Vec3d(c / std::max(1, n));
  }();
  for (const Vec3d& p : centre_line) {
    const Vec3d out = (p - centre).normalized();
    for (int s = 0; s < sides; ++s) {
      const double a = 2.0 * kPi<double> * s / sides;
      scene.vertices.push_back((p + radius_m * (std::cos(a) * out + std::sin(a) * axis)).cast<float>());
      scene.colours.push_back(colour);
    }
  }
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < sides; ++s) {
      const int a = base + i * sides + s, b = base + i * sides + (s + 1) % sides;
      const int c = base + ((i + 1) % n) * sides + s, d = base + ((i + 1) % n) * sides + (s + 1) % sides;
      scene.triangles.push_back({a, c, d});
      scene.triangles.push_back({a, d, b});
    }
}

/// A box from `from` along unit `dir` of `length`, square section `thickness` wide.
inline void append_bar(PlyScene& scene, const Vec3d& from, const Vec3d& dir, double length, double thickness,
                       Rgb8 colour) {
  const Vec3d e1 = 0.5 * thickness * dir.unitOrthogonal(), e2 = 0.5 * thickness * dir.cross(dir.unitOrthogonal());
  const int base = static_cast<int>(scene.vertices.size());
  for (int c = 0; c < 8; ++c) {
    const Vec3d p = from + ((c & 4) ? length : 0.0) * dir + ((c & 1) ? e1 : Vec3d(-e1)) + ((c & 2) ? e2 : Vec3d(-e2));
    scene.vertices.push_back(p.cast<float>());
    scene.colours.push_back(colour);
  }
  // Corner bits: 1 = +e1, 2 = +e2, 4 = far end. Two triangles per face.
  static constexpr int kFaces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : kFaces) {
    scene.triangles.push_back({base + f[0], base + f[1], base + f[2]});
    scene.triangles.push_back({base + f[0], base + f[2], base + f[3]});
  }
}
}  // namespace detail

/// Three bars from the frame's origin along its axes: x red, y green, z blue.
template <typename S>
void append_frame_gizmo(PlyScene& scene, const RigidTransform<S>& T_sensor_frame, double axis_length_m = 0.05,
                        double thickness_m = 0.004) {
  const RigidTransformd T = T_sensor_frame.template cast<double>();
  if (!(T.rotation.allFinite() && T.translation.allFinite())) return;
  static constexpr std::array<Rgb8, 3> kAxisColours{{{230, 30, 30}, {40, 200, 40}, {40, 90, 255}}};
  for (int k = 0; k < 3; ++k)
    detail::append_bar(scene, T.translation, T.rotation.col(k).normalized(), axis_length_m, thickness_m,
                       kAxisColours[static_cast<std::size_t>(k)]);
}

/// A detected circle as a thin closed tube of radius `tube_radius_m`.
template <typename S>
void append_circle(PlyScene& scene, const Circle3<S>& circle, Rgb8 colour = {255, 255, 255},
                   double tube_radius_m = 0.002, int segments = 72) {
  const Circle3<double> c = circle.template cast<double>();
  if (!(c.centre.allFinite() && c.normal.allFinite() && c.normal.norm() > 0.0 && c.radius > 0.0)) return;
  std::vector<Vec3d> line(static_cast<std::size_t>(std::max(3, segments)));
  const Vec3d n = c.normal.normalized(), e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  for (std::size_t k = 0; k < line.size(); ++k) {
    const double a = 2.0 * kPi<double> * static_cast<double>(k) / static_cast<double>(line.size());
    line[k] = c.centre + c.radius * (std::cos(a) * e1 + std::sin(a) * e2);
  }
  detail::append_ring_tube(scene, line, n, tube_radius_m, colour);
}

}  // namespace cpatch::viz
