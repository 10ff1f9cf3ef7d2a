#include <plydem/interface/interface_kernel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <unordered_map>

// The rows of the interface points (InterfacePoints::rows): what the kernel reads of a
// point besides its nodes, shared among the points that have the same.
namespace plydem
{
namespace
{
PointRow
layout_of(const InterfacePoints &ip)
{
  return PointRow(ip.slave_per_point, ip.master_per_point, ip.slave_face_per_point);
}

/// One field of a row: its place in the row, its point array and width.
struct Field
{
  unsigned int at;
  std::vector<double> InterfacePoints::*array;
  unsigned int width;
};

std::vector<Field>
fields_of(const InterfacePoints &ip)
{
  const PointRow r = layout_of(ip);
  const unsigned int ns = ip.slave_per_point, nm = ip.master_per_point,
                     nf = ip.slave_face_per_point;
  std::vector<Field> f = {{r.slave_values, &InterfacePoints::slave_values, ns},
                          {r.master_values, &InterfacePoints::master_values, nm},
                          {r.master_dr, &InterfacePoints::master_dr, nm},
                          {r.master_ds, &InterfacePoints::master_ds, nm},
                          {r.tangent_r, &InterfacePoints::tangent_r, 3},
                          {r.tangent_s, &InterfacePoints::tangent_s, 3},
                          {r.weight, &InterfacePoints::weight, 1}};
  if (nf > 0)
    f.insert(f.end(), {{r.slave_face_dr, &InterfacePoints::slave_face_dr, nf},
                       {r.slave_face_ds, &InterfacePoints::slave_face_ds, nf},
                       {r.slave_tangent_r, &InterfacePoints::slave_tangent_r, 3},
                       {r.slave_tangent_s, &InterfacePoints::slave_tangent_s, 3}});
  return f;
}

/// The row of point @p p from its arrays (which arrays_fit()).
void
fill_row(const InterfacePoints &ip,
         const std::vector<Field> &fields,
         const unsigned int p,
         double *row,
         const unsigned int width)
{
  std::fill(row, row + width, 0.0);
  for (const Field &f : fields)
    std::copy_n((ip.*f.array).data() + std::size_t(p) * f.width, f.width, row + f.at);
}

/// Every array of a row's fields has the size the counts of @p ip give it.
bool
arrays_fit(const InterfacePoints &ip, const std::vector<Field> &fields)
{
  for (const Field &f : fields)
    if ((ip.*f.array).size() != std::size_t(ip.n_points) * f.width)
      return false;
  return true;
}

bool
same_bits(const double *a, const double *b, const unsigned int n)
{
  return std::memcmp(a, b, n * sizeof(double)) == 0;
}

/// Hash of a row: each field quantised to 1e-8 of its @p scale (0: the bits).
std::size_t
row_hash(const std::vector<Field> &fields, const double *row, const std::vector<double> &scale)
{
  std::uint64_t h = 1469598103934665603ull;
  const auto mix = [&](const std::uint64_t k) { h = (h ^ k) * 1099511628211ull; };
  for (unsigned int i = 0; i < fields.size(); ++i)
    for (unsigned int j = 0; j < fields[i].width; ++j)
    {
      const double x = row[fields[i].at + j];
      if (scale[i] > 0)
        mix(static_cast<std::uint64_t>(std::llround(x / scale[i] * 1e8)));
      else
      {
        std::uint64_t bits;
        std::memcpy(&bits, &x, sizeof bits);
        mix(bits);
      }
    }
  return h;
}

/// Whether @p row may share @p known: each field within @p tolerance of its @p scale
/// (bit for bit where the scale is 0).
bool
shares(const std::vector<Field> &fields,
       const double *row,
       const double *known,
       const std::vector<double> &scale,
       const double tolerance)
{
  for (unsigned int i = 0; i < fields.size(); ++i)
  {
    const Field &f = fields[i];
    if (scale[i] == 0)
    {
      if (!same_bits(row + f.at, known + f.at, f.width))
        return false;
      continue;
    }
    for (unsigned int j = 0; j < f.width; ++j)
      if (std::abs(row[f.at + j] - known[f.at + j]) > tolerance * scale[i])
        return false;
  }
  return true;
}
} // namespace

void
share_rows(InterfacePoints &ip, const double tolerance)
{
  const std::vector<Field> fields = fields_of(ip);
  const unsigned int width = layout_of(ip).width, n = ip.n_points;
  ip.rows.clear();
  ip.row_of.clear();
  ip.shared_rows = 0;
  if (!arrays_fit(ip, fields))
    return;
  // Per field: its largest entry over the points (shape values and their derivatives
  // about 1, tangents the face size, weights its area), where rows may be snapped.
  std::vector<double> scale(fields.size(), 0.0);
  if (tolerance > 0)
    for (unsigned int i = 0; i < fields.size(); ++i)
    {
      for (const double x : ip.*fields[i].array)
        scale[i] = std::max(scale[i], std::abs(x));
      if (scale[i] == 0)
        scale[i] = 1;
    }
  ip.row_of.assign(n, 0);
  std::unordered_multimap<std::size_t, unsigned int> known;
  std::vector<double> row(width);
  for (unsigned int p = 0; p < n; ++p)
  {
    fill_row(ip, fields, p, row.data(), width);
    const std::size_t h = row_hash(fields, row.data(), scale);
    // The earliest row it may share, whatever order the map keeps them in.
    unsigned int found = ~0u;
    for (auto [it, e] = known.equal_range(h); it != e; ++it)
      if (it->second < found &&
          shares(fields, row.data(), &ip.rows[std::size_t(it->second) * width], scale, tolerance))
        found = it->second;
    if (found == ~0u)
    {
      found = ip.rows.size() / width;
      known.emplace(h, found);
      ip.rows.insert(ip.rows.end(), row.begin(), row.end());
    }
    else if (tolerance > 0)
      // The point takes the row's values (within the tolerance of its own).
      for (const Field &f : fields)
        std::copy_n(&ip.rows[std::size_t(found) * width + f.at], f.width,
                    (ip.*f.array).data() + std::size_t(p) * f.width);
    ip.row_of[p] = found;
  }
  ip.shared_rows = ip.rows.size() / width;
}

void
share_row(InterfacePoints &ip, const unsigned int p)
{
  if (ip.row_of.size() != ip.n_points)
    return; // no rows yet: share_rows() makes them
  const unsigned int width = layout_of(ip).width;
  std::vector<double> row(width);
  fill_row(ip, fields_of(ip), p, row.data(), width);
  const std::size_t at = std::size_t(ip.row_of[p]) * width;
  if (same_bits(row.data(), &ip.rows[at], width))
    return;
  if (ip.row_of[p] >= ip.shared_rows)
  {
    std::copy(row.begin(), row.end(), ip.rows.begin() + at);
    return;
  }
  ip.row_of[p] = ip.rows.size() / width;
  ip.rows.insert(ip.rows.end(), row.begin(), row.end());
}

bool
rows_match(const InterfacePoints &ip)
{
  if (ip.row_of.size() != ip.n_points)
    return false;
  const std::vector<Field> fields = fields_of(ip);
  const unsigned int width = layout_of(ip).width;
  std::vector<double> row(width);
  for (unsigned int p = 0; p < ip.n_points; ++p)
  {
    fill_row(ip, fields, p, row.data(), width);
    if (std::size_t(ip.row_of[p] + 1) * width > ip.rows.size() ||
        !same_bits(row.data(), &ip.rows[std::size_t(ip.row_of[p]) * width], width))
      return false;
  }
  return true;
}
} // namespace plydem
