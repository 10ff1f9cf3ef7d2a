#include <plydem/io/atomic_file.h>
#include <plydem/io/impactor_vtu.h>

#include <array>
#include <cmath>
#include <iomanip>
#include <vector>

namespace plydem
{
namespace
{
/// Points and triangles of a surface.
struct Surface
{
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<unsigned int, 3>> triangles;

  /// Joins rings i and i + 1 of @p n points each (ring r starts at first + r n).
  void
  band(const unsigned int first, const unsigned int rings, const unsigned int n, const bool closed)
  {
    const unsigned int m = closed ? n : n - 1;
    for (unsigned int r = 0; r + 1 < rings; ++r)
      for (unsigned int j = 0; j < m; ++j)
      {
        const unsigned int a = first + r * n + j, b = first + r * n + (j + 1) % n;
        triangles.push_back({{a, b, a + n}});
        triangles.push_back({{b, b + n, a + n}});
      }
  }
};

constexpr unsigned int n_around = 48, n_up = 16;
constexpr double pi = 3.14159265358979323846;

/// A nose of revolution about the vertical axis: a hemisphere (or a flat disc) with a
/// shank of one radius above it.
Surface
revolution(const ImpactorSpec &s, const double tip_z)
{
  Surface out;
  const double R = s.radius, zc = tip_z + R;
  const bool ball = s.shape == ImpactorSpec::Shape::hemisphere;
  // Rings from the lowest point up: the nose (polar angle) then the shank.
  std::vector<std::pair<double, double>> rings; // (radius, z)
  for (unsigned int i = 1; i <= n_up; ++i)
  {
    const double t = 0.5 * pi * i / n_up;
    rings.emplace_back(ball ? R * std::sin(t) : R * i / n_up, ball ? zc - R * std::cos(t) : tip_z);
  }
  rings.emplace_back(R, (ball ? zc : tip_z) + R);
  out.points.push_back({{s.axis[0], s.axis[1], tip_z}});
  for (const auto &[r, z] : rings)
    for (unsigned int j = 0; j < n_around; ++j)
    {
      const double phi = 2 * pi * j / n_around;
      out.points.push_back({{s.axis[0] + r * std::cos(phi), s.axis[1] + r * std::sin(phi), z}});
    }
  for (unsigned int j = 0; j < n_around; ++j)
    out.triangles.push_back({{0, 1 + (j + 1) % n_around, 1 + j}});
  out.band(1, rings.size(), n_around, true);
  return out;
}

/// A cylinder lying along x or y with its lowest line at tip_z.
Surface
lying_cylinder(const ImpactorSpec &s, const double tip_z)
{
  Surface out;
  const unsigned int along = s.along_x ? 0 : 1, across = 1 - along;
  for (unsigned int end = 0; end < 2; ++end)
    for (unsigned int j = 0; j < n_around; ++j)
    {
      const double phi = 2 * pi * j / n_around;
      std::array<double, 3> p;
      p[along] = s.axis[along] + (end == 0 ? -0.5 : 0.5) * s.length;
      p[across] = s.axis[across] + s.radius * std::sin(phi);
      p[2] = tip_z + s.radius - s.radius * std::cos(phi);
      out.points.push_back(p);
    }
  out.band(0, 2, n_around, true);
  return out;
}
} // namespace

void
write_impactor_vtu(const std::string &path, const ImpactorSpec &spec, const double tip_z,
                   const double force)
{
  const Surface s =
      spec.shape == ImpactorSpec::Shape::cylinder ? lying_cylinder(spec, tip_z) : revolution(spec, tip_z);
  AtomicFile file(path);
  std::ostream &out = file.stream();
  out << std::setprecision(10);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\""
      << s.points.size() << "\" NumberOfCells=\"" << s.triangles.size() << "\">\n"
      << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto &p : s.points)
    out << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  out << "</DataArray>\n</Points>\n<Cells>\n"
         "<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto &t : s.triangles)
    out << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < s.triangles.size(); ++c)
    out << 3 * (c + 1) << '\n';
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < s.triangles.size(); ++c)
    out << "5\n";
  out << "</DataArray>\n</Cells>\n<CellData>\n"
         "<DataArray type=\"Float64\" Name=\"contact_force\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < s.triangles.size(); ++c)
    out << force << '\n';
  out << "</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  file.commit();
}
} // namespace plydem
