#include <plydem/material/orthotropic.h>
#include <plydem/scene/laminate_bending.h>

#include <cmath>

namespace plydem
{
double
BendingStiffness::effective() const
{
  const double g = std::sqrt(D11 * D22);
  const double eta = (D12 + 2 * D66) / g;
  return std::sqrt(D11 * D22 * (eta + 1) / 2);
}

BendingStiffness
bending_stiffness(const Scene &scene)
{
  double h = 0;
  for (const PlySpec &p : scene.plies)
    h += p.thickness;
  BendingStiffness D;
  double z0 = -h / 2;
  for (const PlySpec &p : scene.plies)
  {
    const Voigt66 C =
        rotate_about_z(ply_stiffness(scene.materials.at(p.material)), p.angle_degrees * M_PI / 180);
    // Plane stress: Q_ij = C_ij - C_i3 C_3j / C_33 over i, j in 11, 22, 12 (Voigt 0, 1,
    // 5); the transverse shears do not couple for a rotation about z.
    const auto Q = [&](const int i, const int j)
    { return C[6 * i + j] - C[6 * i + 2] * C[6 * 2 + j] / C[6 * 2 + 2]; };
    const double z1 = z0 + p.thickness, w = (z1 * z1 * z1 - z0 * z0 * z0) / 3;
    D.D11 += Q(0, 0) * w;
    D.D22 += Q(1, 1) * w;
    D.D12 += Q(0, 1) * w;
    D.D66 += Q(5, 5) * w;
    D.D16 += Q(0, 5) * w;
    D.D26 += Q(1, 5) * w;
    z0 = z1;
  }
  return D;
}

double
delamination_threshold(const BendingStiffness &D, const double G_IIc)
{
  return M_PI * std::sqrt(32 * D.effective() * G_IIc / 9);
}
} // namespace plydem
