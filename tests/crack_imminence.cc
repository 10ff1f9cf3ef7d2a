// How the Hoffman index (paper section 5) stands where a grid facet fails by the facet
// criterion (fracture/crack_law.h): a matrix facet normal to the ply's 2 or 3 axis, a
// fibre facet normal to its 1 axis, opening (tensile normal traction). It decides the
// default of Fracture / Imminence (0: no Hoffman gate): a gate at a threshold t would
// hold back every facet failure whose index is below t. Study: 200 000 random stress
// states scaled onto the facet failure surface, in plane stress and in 3D, for the
// T300/976 preset and two materials outside it (a glass/epoxy and a brittle matrix with
// Yc / Yt = 8). The least plane-stress index is a fibre break under transverse
// compression; the test checks the sampled least index against its closed form,
//   F_min = X Xt^2 + a1 Xt - (X Xt - a2)^2 / (4 Y),
// X = 1 / (Xt Xc), Y = 1 / (Yt Yc), a1 = 1/Xt - 1/Xc, a2 = 1/Yt - 1/Yc (sigma_1 = Xt,
// sigma_2 at the minimum of the index), and that it lies below any useful threshold
// for the brittle matrix. doc/verification.md quotes the numbers.
#include "test_tools.h"

#include <plydem/fracture/crack_law.h>
#include <plydem/material/hoffman.h>
#include <plydem/material/orthotropic.h>
#include <plydem/scene/materials.h>

#include <random>

using namespace plydem;
using namespace plydem::test;

namespace
{
/// The largest facet index of the three grid facets at stress @p s (ply frame, tensor
/// components 11 22 33 23 13 12), and the normal stress on that facet.
double
largest_facet_index(const FacetStrength &matrix, const FacetStrength &fibre, const double s[6],
                    double &normal_stress)
{
  const double normals[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  double worst = 0;
  for (unsigned int k = 0; k < 3; ++k)
  {
    const double *n = normals[k];
    const double t[3] = {s[0] * n[0] + s[5] * n[1] + s[4] * n[2], s[5] * n[0] + s[1] * n[1] + s[3] * n[2],
                         s[4] * n[0] + s[3] * n[1] + s[2] * n[2]};
    const double f = facet_index(k == 0 ? fibre : matrix, t, n);
    if (f > worst)
    {
      worst = f;
      normal_stress = s[k];
    }
  }
  return worst;
}

/// What the study finds: the least Hoffman index at facet failure, and the fraction of
/// facet failures the threshold holds back.
struct Study
{
  double least = 1e300;
  double held_back = 0;
};

/// Hoffman's index over @p samples random stress directions scaled onto facet failure;
/// @p plane: plane stress in the ply (sigma_33 = sigma_23 = sigma_13 = 0).
Study
index_at_failure(const OrthotropicMaterial &m, const unsigned int samples, const unsigned int seed,
                 const bool plane, const double threshold)
{
  const HoffmanModel h =
      make_hoffman_model(ply_stiffness(m), m.strengths, 0, 0, 1e-12, 50, 1, m.name.c_str());
  FractureSpec spec;
  const FacetStrength matrix = facet_strength(spec, m, CrackKind::matrix);
  const FacetStrength fibre = facet_strength(spec, m, CrackKind::fibre);
  std::mt19937_64 random(seed);
  std::normal_distribution<double> normal(0, 1);
  Study study;
  unsigned int counted = 0, held = 0;
  for (unsigned int i = 0; i < samples; ++i)
  {
    double d[6];
    for (auto &x : d)
      x = normal(random);
    if (plane)
      d[2] = d[3] = d[4] = 0;
    // Scale onto the facet failure surface: the facet index is homogeneous of degree 2.
    double tn = 0;
    const double f = largest_facet_index(matrix, fibre, d, tn);
    // A facet that fails in shear under pressure: Hoffman's index, which pressure raises
    // the strength of (its linear terms), says the material holds, and the crack waits
    // for it (the gate is part of the criterion, doc/theory.md §8d). The study is of the
    // facets that open: a tensile normal traction.
    if (f <= 0 || tn <= 0)
      continue;
    const double scale = 1 / std::sqrt(f);
    double s[6];
    for (unsigned int k = 0; k < 6; ++k)
      s[k] = scale * d[k];
    const double index = hoffman_index(h, s);
    study.least = std::min(study.least, index);
    ++counted;
    held += index < threshold;
  }
  study.held_back = counted > 0 ? double(held) / counted : 0;
  return study;
}

OrthotropicMaterial
preset(const std::string &name)
{
  for (const auto &m : material_presets())
    if (m.name == name)
      return m;
  std::printf("no preset %s\n", name.c_str());
  std::exit(1);
}
} // namespace

/// The least Hoffman index in plane stress at a fibre break, in closed form.
double
fibre_break_least_index(const HoffmanStrengths &st)
{
  const double X = 1 / (st.Xt * st.Xc), Y = 1 / (st.Yt * st.Yc);
  const double a1 = 1 / st.Xt - 1 / st.Xc, a2 = 1 / st.Yt - 1 / st.Yc;
  return X * st.Xt * st.Xt + a1 * st.Xt - std::pow(X * st.Xt - a2, 2) / (4 * Y);
}

int
main()
{
  const OrthotropicMaterial t300 = preset("T300/976");
  // Outside the study: a glass/epoxy (E-glass/MY750, Soden et al. 1998) and a brittle
  // matrix with Yc / Yt = 8.
  OrthotropicMaterial glass = t300;
  glass.name = "glass/epoxy";
  glass.E1 = 45.6e9;
  glass.E2 = glass.E3 = 16.2e9;
  glass.G12 = glass.G13 = 5.83e9;
  glass.G23 = 5.78e9;
  glass.nu12 = glass.nu13 = 0.278;
  glass.nu23 = 0.4;
  glass.strengths = {1280e6, 800e6, 40e6, 145e6, 40e6, 145e6, 73e6, 73e6, 50e6};
  OrthotropicMaterial brittle = t300;
  brittle.name = "brittle matrix";
  brittle.strengths.Yt = brittle.strengths.Zt = 25e6;
  brittle.strengths.Yc = brittle.strengths.Zc = 200e6;
  for (const OrthotropicMaterial *m : std::vector<const OrthotropicMaterial *>{&t300, &glass, &brittle})
  {
    const Study plane = index_at_failure(*m, 200000, 1, true, 0.9);
    const Study solid = index_at_failure(*m, 200000, 2, false, 0.9);
    const double closed = fibre_break_least_index(m->strengths);
    std::printf("%s: least Hoffman index at an opening facet's failure: %.4f in plane stress "
                "(closed form %.4f), %.4f in 3D; a gate at 0.9 would hold back %.2f %% (plane) "
                "and %.2f %% (3D) of them\n",
                m->name.c_str(), plane.least, closed, solid.least, 100 * plane.held_back,
                100 * solid.held_back);
    // Sampling finds the minimum from above; 200 000 samples come within 0.01 of it here
    // (0.008, 0.004 and 0.0003 for the three materials): 0.02.
    check(plane.least >= closed - 1e-9 && plane.least < closed + 0.02,
          m->name + ": the least plane-stress index is the fibre break's closed form");
  }
  check(fibre_break_least_index(brittle.strengths) < 0,
        "brittle matrix: the least index is negative, so no Hoffman threshold is safe (the gate is "
        "off by default)");
  return finish();
}
