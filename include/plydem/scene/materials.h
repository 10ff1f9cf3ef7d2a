#pragma once
/// @file Named material presets with cited data.
#include <plydem/material/orthotropic.h>

#include <vector>

namespace plydem
{
/// The built-in materials: T300/976, AS4/PEEK, T300/977-2.
const std::vector<OrthotropicMaterial> &
material_presets();
} // namespace plydem
