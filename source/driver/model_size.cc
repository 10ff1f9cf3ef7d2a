#include <plydem/driver/model_size.h>
#include <plydem/scene/text.h>

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

namespace plydem
{
namespace
{
struct PlyCounts
{
  double cells, nodes, face_cells, face_nodes;
};

PlyCounts
ply_counts(const Scene &scene, const PlySpec &p)
{
  const double d = scene.mesh.degree;
  const double per_quad = scene.mesh.cell_type == CellType::wedge ? 2 : 1;
  const double nx = p.cells_x, ny = p.cells_y, nz = p.cells_z;
  // Wedges split each hexahedron and keep its lattice of nodes, degree 2 included
  // (the diagonal's midpoint is a node of both halves).
  return {per_quad * nx * ny * nz, (d * nx + 1) * (d * ny + 1) * (d * nz + 1), per_quad * nx * ny,
          (d * nx + 1) * (d * ny + 1)};
}

std::string
mib(const double bytes)
{
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(0);
  s << bytes / 1048576.0 << " MiB";
  return s.str();
}
} // namespace

ModelSize
estimate_model_size(const Scene &scene, const unsigned int threads)
{
  ModelSize m;
  const bool wedge = scene.mesh.cell_type == CellType::wedge;
  const unsigned int d = scene.mesh.degree;
  const double nodes_per_cell = wedge ? (d == 1 ? 6 : 18) : (d == 1 ? 8 : 27);
  const double qp_per_cell = nodes_per_cell; // Gauss rules of degree + 1 points a direction
  for (std::size_t k = 0; k < scene.plies.size(); ++k)
  {
    const PlyCounts c = ply_counts(scene, scene.plies[k]);
    m.cells += c.cells;
    m.nodes += c.nodes;
    m.largest_ply_values = std::max(m.largest_ply_values, c.cells * nodes_per_cell);
    const auto &mat = scene.materials.at(scene.plies[k].material);
    if (scene.plasticity.enabled && mat.strengths.set())
      m.plastic_points += c.cells * qp_per_cell;
    if (k + 1 == scene.plies.size() || k >= scene.interfaces.size() ||
        scene.interfaces[k].law == InterfaceSpec::Law::free)
      continue;
    // The slave is the ply with more faces at the interface.
    const PlyCounts a = c, b = ply_counts(scene, scene.plies[k + 1]);
    const PlyCounts &slave = a.face_cells >= b.face_cells ? a : b;
    const bool nodal = scene.interfaces[k].nodal_quadrature && !(wedge && d == 2);
    const double face_points = wedge ? (d == 1 ? 3 : 7) : (d + 1) * (d + 1);
    const double points = nodal ? slave.face_nodes : slave.face_cells * face_points;
    m.interface_points += points;
    if (scene.interfaces[k].law != InterfaceSpec::Law::tied)
      m.debonding_points += points;
  }
  if (scene.regions.on)
  {
    // The continuum's grid over the plan (an upper bound: its box is left out), a layer
    // per group of plies, and its transition ties (one point per edge node of each ply).
    const RegionSpec &r = scene.regions;
    const double nx = std::ceil(scene.length_x / r.cell_size) + 2,
                 ny = std::ceil(scene.length_y / r.cell_size) + 2,
                 layers = std::ceil(double(scene.plies.size()) / r.plies_per_layer);
    const double cells = nx * ny * layers * (wedge ? 2 : 1);
    m.cells += cells;
    m.nodes += (d * nx + 1) * (d * ny + 1) * (d * layers + 1);
    m.largest_ply_values = std::max(m.largest_ply_values, cells * nodes_per_cell);
    for (const auto &ply : scene.plies)
      m.interface_points += 2.0 * (d * (ply.cells_x + ply.cells_y) + 2) * (d * ply.cells_z + 1);
  }
  m.bytes = 160.0 * 1048576 + 720 * m.cells + 405 * m.nodes + 215 * m.interface_points +
            500 * m.debonding_points + 90 * m.plastic_points + 24.0 * threads * m.nodes +
            274 * m.largest_ply_values;
  return m;
}

double
available_memory()
{
  std::ifstream in("/proc/meminfo");
  for (std::string key; in >> key;)
  {
    double kb = 0;
    in >> kb;
    if (key == "MemAvailable:")
      return kb * 1024;
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  return 0;
}

namespace
{
/// A field of /proc/self/status in bytes ("VmSize:"); 0 if absent.
double
status_bytes(const std::string &field)
{
  std::ifstream in("/proc/self/status");
  for (std::string key; in >> key;)
  {
    if (key == field)
    {
      double kb = 0;
      in >> kb;
      return kb * 1024;
    }
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  return 0;
}

/// A number of bytes from a cgroup file ("max": none, infinite).
double
cgroup_value(const std::string &path)
{
  std::ifstream in(path);
  std::string v;
  if (!(in >> v) || v == "max")
    return std::numeric_limits<double>::infinity();
  try
  {
    return std::stod(v);
  }
  catch (const std::exception &)
  {
    return std::numeric_limits<double>::infinity();
  }
}

/// What this process's cgroup (v2, else v1) still allows: its limit less its usage.
double
cgroup_headroom()
{
  std::ifstream in("/proc/self/cgroup");
  for (std::string line; std::getline(in, line);)
  {
    const auto colon = line.rfind(':');
    if (colon == std::string::npos)
      continue;
    const std::string path = line.substr(colon + 1);
    if (line.rfind("0::", 0) == 0)
    {
      const std::string d = "/sys/fs/cgroup" + path;
      const double max = cgroup_value(d + "/memory.max");
      if (std::isfinite(max))
        return max - cgroup_value(d + "/memory.current");
    }
    else if (line.find(":memory:") != std::string::npos)
    {
      const std::string d = "/sys/fs/cgroup/memory" + path;
      const double max = cgroup_value(d + "/memory.limit_in_bytes");
      // v1 reports "no limit" as a number near 2^63.
      if (std::isfinite(max) && max < 1e18)
        return max - cgroup_value(d + "/memory.usage_in_bytes");
    }
  }
  return std::numeric_limits<double>::infinity();
}
} // namespace

MemoryLimit
memory_limit()
{
  MemoryLimit m;
  const double available = available_memory();
  m.bytes = available > 0 ? available : std::numeric_limits<double>::infinity();
  m.source = "of memory this machine has available (MemAvailable in /proc/meminfo)";
  rlimit r{};
  if (getrlimit(RLIMIT_AS, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
  {
    // The address space the process may still map: its limit less what it maps now.
    const double room = double(r.rlim_cur) - status_bytes("VmSize:");
    if (room < m.bytes)
    {
      m.bytes = std::max(0.0, room);
      m.source = "of address space this process may still map (its limit, ulimit -v, less "
                 "what it maps already)";
    }
  }
  const double cgroup = cgroup_headroom();
  if (cgroup < m.bytes)
  {
    m.bytes = std::max(0.0, cgroup);
    m.source = "that this process's control group may still use (memory.max, e.g. a batch "
               "system's limit, less its usage)";
  }
  return m;
}

ModelSize
check_model_size(const Scene &scene, const unsigned int threads, const unsigned int processes)
{
  const ModelSize m = estimate_model_size(scene, threads);
  std::ostringstream s;
  s.precision(3);
  s << "bad input in " << printable(scene.file) << ": the model has " << m.cells << " cells, "
    << m.nodes << " nodes and " << m.interface_points << " interface points";
  const std::string what =
      "; allowed: fewer cells ('Mesh / Cells in x', 'Cells in y', 'Ply cells in x', 'Ply cells "
      "in y', 'Cells per ply thickness', 'Polynomial degree') or fewer plies ('Laminate / "
      "Layup')";
  // Degrees of freedom and cells are numbered with unsigned int.
  const double index_limit = std::numeric_limits<unsigned int>::max();
  if (3 * m.nodes > index_limit || m.cells > index_limit)
    throw InputError(s.str() + ", more than the " + std::to_string(index_limit / 1e9).substr(0, 4) +
                     " billion cells or degrees of freedom (3 per node) an index can number" +
                     what);
  const MemoryLimit limit = memory_limit();
  // A limit of the process (address space, control group) binds this rank alone.
  const bool machine = limit.source.rfind("of memory this machine", 0) == 0;
  if (std::isfinite(limit.bytes) && (machine ? processes : 1) * m.bytes > limit.bytes)
    throw InputError(s.str() + "; a run needs about " + mib(m.bytes) +
                     " (about 2.25 kB per cell)" +
                     (processes > 1 && machine
                          ? " on each of the " + std::to_string(processes) +
                                " MPI ranks on this machine (each holds the whole model)"
                          : std::string()) +
                     ", more than the " + mib(limit.bytes) + " " + limit.source + what);
  return m;
}
} // namespace plydem
