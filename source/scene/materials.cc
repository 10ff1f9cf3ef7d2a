#include <plydem/scene/materials.h>

namespace plydem
{
const std::vector<OrthotropicMaterial> &
material_presets()
{
  static const std::vector<OrthotropicMaterial> presets = []
  {
    std::vector<OrthotropicMaterial> m;
    {
      // Mohammadi, Owen & Peric (2002) Table 2 (from Liu, Kutlu & Chang 1993):
      // E1 = 139.3 GPa, E2 = 9.7 GPa, nu = 0.3. Not given there: G12 = G13 = 5.58 GPa from
      // Chang & Chang, J. Compos. Mater. 21 (1987) 834 for T300/976; transverse isotropy
      // E3 = E2, nu13 = nu12; nu23 = 0.4 assumed, G23 = E2 / (2 (1 + nu23)). Density: the
      // paper gives 1380-2000 kg/m^3; 1540 kg/m^3 (cured T300/epoxy) is used.
      OrthotropicMaterial t;
      t.name = "T300/976";
      t.E1 = 139.3e9;
      t.E2 = 9.7e9;
      t.E3 = 9.7e9;
      t.G12 = 5.58e9;
      t.G13 = 5.58e9;
      t.G23 = 9.7e9 / (2 * 1.4);
      t.nu12 = 0.3;
      t.nu13 = 0.3;
      t.nu23 = 0.4;
      t.density = 1540; // Strengths, Table 2: Xt = 1150, Xc = 1120 (printed as "transverse" in the
                        // paper; it
      // is the longitudinal compressive strength), Yt = 40, Yc = 170, S = 100 MPa.
      // Through the thickness (not given): transverse isotropy Zt = Yt, Zc = Yc,
      // S13 = S12; S23 = Yc / (2 (1 + p)) = 68 MPa with p = 0.25 (Puck's fracture-plane
      // relation, assumed).
      t.strengths.Xt = 1150e6;
      t.strengths.Xc = 1120e6;
      t.strengths.Yt = 40e6;
      t.strengths.Yc = 170e6;
      t.strengths.Zt = 40e6;
      t.strengths.Zc = 170e6;
      t.strengths.S12 = 100e6;
      t.strengths.S13 = 100e6;
      t.strengths.S23 = 68e6;
      t.source = "Mohammadi et al. 2002 Table 2; G12 = G13 from Chang & Chang 1987; "
                 "E3 = E2, nu23 = 0.4 assumed; density 1540 kg/m^3 chosen; strengths Table 2, "
                 "Zt = Yt, Zc = Yc, S13 = S12, S23 = 68 MPa assumed";
      m.push_back(t);
    }
    {
      // Camanho, Davila & de Moura, J. Compos. Mater. 37 (2003) 1415, DCB of AS4/PEEK.
      OrthotropicMaterial t;
      t.name = "AS4/PEEK";
      t.E1 = 122.7e9;
      t.E2 = 10.1e9;
      t.E3 = 10.1e9;
      t.G12 = 5.5e9;
      t.G13 = 5.5e9;
      t.G23 = 3.7e9;
      t.nu12 = 0.25;
      t.nu13 = 0.25;
      t.nu23 = 0.45;
      t.density = 1570;
      t.source = "Camanho, Davila & de Moura 2003 (AS4/PEEK DCB)";
      m.push_back(t);
    }
    {
      // Alfano & Crisfield, IJNME 50 (2001) 1701, the Mi et al. DCB: E11, E22, G12, nu12.
      // Transverse isotropy assumed for E33 = E22, G13 = G12, nu13 = nu12; nu23 = 0.45
      // assumed, G23 = E22 / (2 (1 + nu23)); density 1600 kg/m^3 assumed.
      OrthotropicMaterial t;
      t.name = "T300/977-2";
      t.E1 = 135.3e9;
      t.E2 = 9.0e9;
      t.E3 = 9.0e9;
      t.G12 = 5.2e9;
      t.G13 = 5.2e9;
      t.G23 = 9.0e9 / (2 * 1.45);
      t.nu12 = 0.24;
      t.nu13 = 0.24;
      t.nu23 = 0.45;
      t.density = 1600;
      t.source = "Alfano & Crisfield 2001 (DCB); transverse isotropy, nu23 = 0.45 and "
                 "density 1600 kg/m^3 assumed";
      m.push_back(t);
    }
    return m;
  }();
  return presets;
}
} // namespace plydem
